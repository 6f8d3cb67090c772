"""Study files: the shipped studies reproduce the paper's Cases A and B and the robustness
study as they were written in code, to the last bit; every bad study is one line naming the
file and the field, exit 2, nothing written; --set, gains files, Monte Carlo seeds, n-joint
robots and figures, and the Python API."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from support import legacy_scenarios as legacy
from support.harness import ROOT
from talon_robotics.runtime import api, closed_loop_c, models, studies
from talon_robotics.runtime.cli import main
from talon_robotics.runtime.plan import resolve
from talon_robotics.runtime.runner import aggregate
from talon_robotics.runtime.simulate import Settings, simulate
from talon_robotics.runtime.study import StudyFileError, load, with_changes

needs_cc = pytest.mark.skipif(not closed_loop_c.available(), reason="no C compiler")
PAPER_LAWS = ("bfasmc_nn", "fntsmc_leso", "ladrc", "computed_torque")


def shipped(name: str, **changes):
    return with_changes(load(studies.find(name)), **changes)


def same(a: dict, b: dict, where: str):
    assert a["joints"] == b["joints"], where
    for flag in ("nan_torque", "nan_state", "blew_up", "lost_tracking", "saturated", "faults"):
        assert a[flag] == b[flag], f"{where}: {flag}"


# ---- the shipped studies are the paper's, to the last bit ------------------------------------

@needs_cc
@pytest.mark.parametrize("name, legacy_scenario", [("case-a", legacy.case_a), ("case-b", legacy.case_b)])
def test_shipped_cases_reproduce_the_studies_as_they_were_coded(name, legacy_scenario):
    """The study file (sinusoid with a pi/2 phase, degrees as 2.8*(pi/180), a task reference
    planned on the Table 1 arm) gives the reference, initial state and noise of the code it
    replaced, so every metric of every law agrees exactly, for both gain sets of today."""
    plan = resolve(shipped(name, gains=("paper", "matched")))
    scenario = plan.scenarios[0]
    old = legacy_scenario()
    np.testing.assert_array_equal(scenario.q0, old.q0)
    t = np.arange(int(round(old.duration / 1e-4))) * 1e-4
    for field_name in ("q", "dq", "ddq"):
        np.testing.assert_array_equal(getattr(scenario.reference(t), field_name), getattr(old.reference(t), field_name))
    for gain_set in ("paper", "matched"):
        for law in PAPER_LAWS:
            settings = Settings(dt=1e-4, backend="c", gains=gain_set)
            ours = simulate(scenario, law, settings, params=plan.params[gain_set][law])
            theirs = simulate(old, law, settings)
            same(ours.metrics, theirs.metrics, f"{name} {gain_set} {law}")


@needs_cc
def test_shipped_robustness_reproduces_every_variant():
    plan = resolve(shipped("robustness", duration=2.0))
    old = {s.key: s for s in legacy.robustness(duration=2.0, dropout_start=1.0)}
    assert [s.key for s in plan.scenarios] == list(old)
    for scenario in plan.scenarios:
        reference = old[scenario.key]
        if scenario.key == "dropout 50 ms":        # the file's dropout starts at 5 s, past 2 s here
            continue
        assert (scenario.mass_scale, scenario.limit_scale, scenario.disturbances) == \
            (reference.mass_scale, reference.limit_scale, reference.disturbances), scenario.key
        for law in ("fntsmc_leso", "computed_torque"):
            settings = Settings(dt=1e-4, backend="c", gains="paper")
            same(simulate(scenario, law, settings, params=plan.params["paper"][law]).metrics,
                 simulate(reference, law, settings).metrics, f"{scenario.key} {law}")


def test_checked_in_case_a_numbers_hold_for_the_smooth_laws():
    """docs/results/case-a/metrics.json (the paper gains) against a fresh run of the shipped
    study: FNTSMC-LESO and computed torque are smooth closed loops, so they agree to
    round-off; BFASMC-NN and LADRC switch and limit-cycle, and are compared in the tests above."""
    if not closed_loop_c.available():
        pytest.skip("no C compiler")
    checked_in = json.loads((ROOT / "docs" / "results" / "case-a" / "metrics.json").read_text())
    plan = resolve(shipped("case-a", gains=("paper",), controllers={"fntsmc_leso": {}, "computed_torque": {}}))
    result = api.run(plan.study, backend="c")
    for law in ("fntsmc_leso", "computed_torque"):
        for ours, theirs in zip(api.metrics(result)[law]["joints"], checked_in["controllers"][law]["joints"]):
            for key in ("rmse", "rmse_after_1s", "max_abs_e_after_1s", "tau_variation_per_s", "energy"):
                assert ours[key] == pytest.approx(theirs[key], rel=1e-9), (law, key)


# ---- bad studies: one line, exit 2, nothing written ---------------------------------------------

GOOD = {"name": "sine", "robot": "paper_arm", "controllers": ["computed_torque"], "gains": "robot",
        "reference": {"type": "sinusoid", "amplitude": 0.3, "frequency": 0.5}, "duration": 0.2, "dt": 1.0e-3}


def _with(**changes):
    study = json.loads(json.dumps(GOOD))
    for key, value in changes.items():
        if value is None:
            study.pop(key)
        else:
            study[key] = value
    return study


BAD = [
    (_with(duraton=1.0), "duraton: unknown field 'duraton' (did you mean 'duration'?)"),
    (_with(controllers=["pid"]), "controllers.pid: unknown controller"),
    (_with(controllers={"ladrc": {"w0": 10}}), "controllers.ladrc.w0: unknown gain (did you mean 'wo'?)"),
    (_with(controllers={"ladrc": {"wo": [1, 2, 3]}}), "controllers.ladrc.wo: expected one number or 2, got 3"),
    (_with(gains="papr"), "gains: unknown gain set 'papr' (did you mean 'paper'?)"),
    (_with(reference={"type": "sinusoid", "amplitude": [0.3, 0.3, 0.3], "frequency": 0.5}),
     "reference.amplitude: expected 2 numbers (one per joint) or one number, got 3"),
    (_with(reference={"type": "sine", "amplitude": 0.3}), "reference.type: unknown value 'sine' (did you mean 'sinusoid'?)"),
    (_with(initial={"q": [0.1]}), "initial.q: expected 2 numbers (one per joint) or one number, got 1"),
    (_with(duration=-1), "duration: expected a number > 0, got -1"),
    (_with(dt=0), "dt: expected a number > 0, got 0"),
    (_with(dt=".nan"), "dt: expected a number, got '.nan'"),
    (_with(duration=None), "duration: missing required field"),
    (_with(robot="no_such_robot.yaml"), "robot: no robot file"),
    (_with(reference={"type": "csv", "file": "ref.csv"}), "reference.file: "),
    (_with(disturbances={"dropout": {"start": -1.0, "duration": 0.05}}), "disturbances.dropout.start: expected a number >= 0"),
    (_with(seeds=[1, 1]), "seeds: a seed appears twice"),
    (_with(controllers={"bfasmc_nn": {"rbf_width": 0.05}}),
     "controllers.bfasmc_nn.rbf_width: the RBF Gaussians (width 0.05) are too narrow for their centres' "
     "span [-1, 1] in double: kappa (half + h)^2 = 977 > 688"),
    (_with(controllers={"bfasmc_nn": {"rbf_width": 0.1}}, embedded={"precision": "float"}),
     "controllers.bfasmc_nn.rbf_width: the RBF Gaussians (width 0.1) are too narrow for their centres' "
     "span [-1, 1] in float: kappa (half + h)^2 = 244 > 67.3"),
    (_with(controllers={"bfasmc_nn": {"centre_min": 1.0, "centre_max": -1.0}}),
     "controllers.bfasmc_nn.centre_min: centre_max (-1) must exceed centre_min (1)"),
    # gains outside the domain where the law's maths holds (DOMAINS of the control module)
    (_with(controllers={"bfasmc_nn": {"gam": 2.5}}),
     "controllers.bfasmc_nn.gam: 2.5 is outside the gain's domain: expected in (1, 2)"),
    (_with(controllers={"bfasmc_nn": {"eps": [0.005, -0.001]}}),
     "controllers.bfasmc_nn.eps: -0.001 is outside the gain's domain: expected > 0"),
    (_with(controllers={"fntsmc_leso": {"rho": 1.0}}),
     "controllers.fntsmc_leso.rho: 1 is outside the gain's domain: expected in (0, 1)"),
    (_with(controllers={"ladrc": {"setpoint_form": 0.5}}),
     "controllers.ladrc.setpoint_form: 0.5 is outside the gain's domain: expected 0 or 1"),
    (_with(controllers={"pd_gravity": {"kd": -1}}),
     "controllers.pd_gravity.kd: -1 is outside the gain's domain: expected >= 0"),
    (_with(controllers={"computed_torque": {"tau_max": 0}}),
     "controllers.computed_torque.tau_max: 0 is outside the gain's domain: expected > 0"),
]


@pytest.mark.parametrize("study, message", BAD, ids=[m.split(":")[0] + f"-{i}" for i, (_, m) in enumerate(BAD)])
def test_a_bad_study_is_one_line_exit_2_and_nothing_written(study, message, tmp_path, capsys):
    (tmp_path / "ref.csv").write_text("t,q1,x2\n0,0,0\n1,0,0\n")      # wrong column names
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(study))
    out = tmp_path / "out"
    assert main([str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"simulate: error: {path}: "), err
    assert message in err[0], err[0]
    assert not out.exists()


def test_a_csv_reference_with_the_right_columns_runs(tmp_path):
    t = np.linspace(0.0, 1.0, 101)
    rows = np.column_stack([t, 0.2 * np.sin(t), 0.1 * t])
    np.savetxt(tmp_path / "ref.csv", rows, delimiter=",", header="t,q1,q2", comments="")
    study = api.parse_study(_with(reference={"type": "csv", "file": "ref.csv"}, duration=0.5), tmp_path)
    reference = resolve(study).scenarios[0].reference(np.array([0.0, 0.5, 2.0]))
    np.testing.assert_allclose(reference.q[:2], [[0.0, 0.0], [0.2 * math.sin(0.5), 0.05]], atol=1e-6)
    np.testing.assert_allclose(reference.q[2], rows[-1, 1:])            # held after the end
    np.testing.assert_array_equal(reference.dq[2], 0.0)


def test_an_unknown_study_name_lists_the_shipped_ones(capsys):
    assert main(["case-c"]) == 2
    listed = capsys.readouterr().err.split("(")[-1].rstrip(")\n").split(", ")
    assert {"case-a", "case-b", "robustness", "case-a-mcu", "embedded-sweep"} <= set(listed)


# ---- gains: --set, gains files -----------------------------------------------------------------

def test_set_and_gains_files_reach_the_controllers(tmp_path):
    gains_file = tmp_path / "tuned.yaml"
    gains_file.write_text("fntsmc_leso: {k1: [800, 900], k2: 150}\n")
    out = tmp_path / "out"
    assert main(["case-a", "--controller", "fntsmc_leso,computed_torque", "--duration", "0.1", "--backend",
                 "python", "--gains-file", str(gains_file), "--set", "computed_torque.wn=40",
                 "--set", "fntsmc_leso.rho=0.6", "--out", str(out)]) == 0
    params = json.loads((out / "metrics.json").read_text())["settings"]["controller_params"]
    assert params["fntsmc_leso"]["k1"] == [800.0, 900.0] and params["fntsmc_leso"]["k2"] == [150.0, 150.0]
    assert params["fntsmc_leso"]["rho"] == [0.6, 0.6] and params["computed_torque"]["wn"] == [40.0, 40.0]
    assert params["fntsmc_leso"]["dt"] == 1e-4                            # the study's period


def test_a_bad_set_names_the_option(capsys):
    assert main(["case-a", "--set", "fntsmc_leso.kk=1", "--duration", "0.1"]) == 2
    assert "simulate: error: --set: fntsmc_leso.kk: unknown gain" in capsys.readouterr().err


def test_a_gain_outside_its_domain_names_the_option_or_the_gains_file(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["case-a", "--set", "bfasmc_nn.w_max=0", "--duration", "0.1", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["simulate: error: --set: bfasmc_nn.w_max: 0 is outside the gain's domain: expected > 0"], err
    gains_file = tmp_path / "tuned.yaml"
    gains_file.write_text("bfasmc_nn: {learn_after_switch: 2}\n")
    assert main(["case-a", "--gains-file", str(gains_file), "--duration", "0.1", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"simulate: error: {gains_file}: bfasmc_nn.learn_after_switch: "
                                               "2 is outside the gain's domain: expected 0 or 1"), err
    assert not out.exists()


# ---- Monte Carlo ------------------------------------------------------------------------------

def test_monte_carlo_mean_and_std_by_hand():
    def metrics(rmse, flag):
        return {"joints": [{"rmse": rmse, "settling_time": None}], "nan_torque": False, "nan_state": False,
                "blew_up": False, "lost_tracking": flag, "saturated": False, "faults": 0.0}
    out = aggregate([metrics(1.0, False), metrics(2.0, False), metrics(6.0, True)], (0, 1, 2))
    assert out["joints"][0]["rmse"] == 3.0
    assert out["std"]["joints"][0]["rmse"] == pytest.approx(math.sqrt((4 + 1 + 9) / 3), rel=1e-15)
    assert out["joints"][0]["settling_time"] is None and out["lost_tracking"] is True
    assert set(out["seeds"]) == {"0", "1", "2"} and out["seeds"]["2"]["joints"][0]["rmse"] == 6.0


# ---- robots of n joints, figures, the Python API -----------------------------------------------

def n_joint_study(robot: Path, n: int, **changes):
    data = {"name": f"{robot.stem}_sine", "robot": str(robot), "gains": "robot",
            "reference": {"type": "sinusoid", "amplitude": 0.3, "frequency": 0.5,
                          "phase": [0.5 * k for k in range(n)]},
            "duration": 3.0, "dt": 1.0e-4, "disturbances": {"torque_noise_std": 0.1}, **changes}
    return api.parse_study(data, ROOT)


@needs_cc
@pytest.mark.parametrize("robot, n", [(ROOT / "tests" / "robots" / "chain3_standard.yaml", 3),
                                      (ROOT / "tests" / "robots" / "chain7_standard.yaml", 7)],
                         ids=["3 joints", "7 joints"])
def test_every_controller_runs_on_a_robot_that_is_not_the_papers(robot, n):
    """Issue 8's acceptance: finite metrics for every generated law; computed torque and
    PD + gravity track the 0.5 Hz, 0.3 rad sinusoid within 1e-2 rad after the first second;
    on the 3-joint arm no law sits at its torque limit more than 20 % of the run."""
    result = api.run(n_joint_study(robot, n), backend="c")
    table = api.metrics(result)
    assert set(table) == set(models.laws(result.plan.robot))
    for law, m in table.items():
        assert not (m["nan_torque"] or m["nan_state"] or m["blew_up"]), law
        assert all(j["rmse"] is not None and math.isfinite(j["rmse"]) for j in m["joints"]), law
        if n == 3:
            assert max(j["saturated_fraction"] for j in m["joints"]) <= 0.2, law
    for law in ("computed_torque", "pd_gravity"):
        assert max(j["rmse_after_1s"] for j in table[law]["joints"]) < 1e-2, law


def test_figures_for_n_joints_and_one_panel_per_controller(tmp_path):
    robot = ROOT / "docs" / "examples" / "three_link.yaml"
    study = n_joint_study(robot, 3, duration=0.2, controllers=["computed_torque", "pd_gravity"],
                          figures={"layout": "per_controller"}, seeds=[0, 1])
    result = api.run(study, backend="python")
    report = api.write(result, tmp_path)
    for name in ("q3.png", "e3.png", "tau3.png", "errors.png", "timeseries_pd_gravity.csv"):
        assert (tmp_path / name).stat().st_size > 0, name
    data = json.loads((tmp_path / "metrics.json").read_text())
    assert set(data["controllers"]["computed_torque"]["seeds"]) == {"0", "1"}
    assert len(data["controllers"]["computed_torque"]["std"]["joints"]) == 3
    assert "![e3](e3.png)" in report.read_text()


def test_the_python_api_loads_changes_runs_and_reads():
    study = api.change(api.load_study("case-a"), duration=0.3, gains=("robot",),
                       controllers={"computed_torque": {"wn": 30.0}})
    result = api.run(study, backend="python")
    run = result.run("computed_torque")
    assert run.q.shape == (3000, 2) and np.all(np.isfinite(run.tau_applied))
    assert np.array_equal(run.params["wn"], [30.0, 30.0])
    assert api.metrics(result)["computed_torque"]["joints"][0]["rmse"] == run.metrics["joints"][0]["rmse"]
    with pytest.raises(StudyFileError, match="controllers.computed_torque.wm: unknown gain"):
        api.plan(api.change(study, controllers={"computed_torque": {"wm": 1.0}}))
