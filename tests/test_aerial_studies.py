"""Studies with a platform: the coupled loop's two backends agree, the fixed-base twin is
the study's own fixed-base run, a platform that holds still stays put, the platform metrics
are what the time series say, bad platform sections are one line, and `simulate` writes the
coupled report."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
import yaml
from talon_robotics.runtime import closed_loop_c, studies
from talon_robotics.runtime.aerial.integrate import rotation
from talon_robotics.runtime.aerial.metrics import platform_metrics, rpy_deg, tilt_deg, yaw_rad
from talon_robotics.runtime.aerial.run import quaternion_from_rpy
from talon_robotics.runtime.aerial.settings import PlatformSettings
from talon_robotics.runtime.cli import main
from talon_robotics.runtime.plan import resolve
from talon_robotics.runtime.simulate import Settings, simulate
from talon_robotics.runtime.study import StudyFileError, load, parse, with_changes

needs_cc = pytest.mark.skipif(not closed_loop_c.available(), reason="no C compiler")


def aerial(name: str = "aerial-case-a", **changes):
    return with_changes(load(studies.find(name)), **changes)


# ---- attitude helpers by hand ------------------------------------------------------------------

def test_quaternion_from_rpy_is_rz_ry_rx_and_rpy_inverts_it():
    rpy = (0.3, -0.2, 1.1)
    q = quaternion_from_rpy(rpy)
    r, p, y = rpy
    Rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    Ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    Rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    np.testing.assert_allclose(rotation(q), Rz @ Ry @ Rx, atol=1e-15)
    np.testing.assert_allclose(rpy_deg(q[None])[0], np.degrees(rpy), atol=1e-12)
    assert math.isclose(yaw_rad(q[None])[0], y, abs_tol=1e-15)


def test_tilt_is_the_angle_between_body_z_and_world_z():
    q = quaternion_from_rpy((0.0, math.radians(30.0), math.radians(70.0)))   # yaw does not tilt
    assert math.isclose(tilt_deg(q[None])[0], 30.0, abs_tol=1e-12)


def test_platform_metrics_by_hand():
    t = np.array([0.0, 0.5, 1.0, 1.5])
    q = np.zeros((4, 9))
    q[:, 3:7] = [0, 0, 0, 1]
    q[:, 0] = [0.0, 0.3, 0.1, 0.0]          # drift 0, 0.3, 0.1, 0 m along x
    q[1, 3:7] = quaternion_from_rpy((math.radians(10), 0, 0))
    thrust = np.array([[1.0, 2.0], [0.0, 2.0], [1.0, 2.0], [1.0, 5.0]])
    m = platform_metrics(t, q, (0, 0, 0), 0.0, thrust, np.array([5.0, 5.0]))
    assert math.isclose(m["drift_max_m"], 0.3) and math.isclose(m["drift_after_1s_m"], 0.1)
    assert math.isclose(m["drift_rmse_m"], math.sqrt((0.09 + 0.01) / 4))
    assert math.isclose(m["offset_after_1s_m"], 0.05) and math.isclose(m["sway_after_1s_m"], 0.05)
    assert math.isclose(m["tilt_max_deg"], 10.0, rel_tol=1e-12) and m["tilt_after_1s_deg"] == 0.0
    assert m["thrust_at_limit_fraction"] == 0.5     # rotor 1 at 0, rotor 2 at 5 N


# ---- bad platform sections ---------------------------------------------------------------------

def _study(**top) -> dict:
    data = yaml.safe_load(studies.find("aerial-case-a").read_text())
    data.update(top)
    return data


@pytest.mark.parametrize("platform, field, words", [
    ({"hovr": [0, 0, 1]}, "platform.hovr", "did you mean 'hover'"),
    ({"hover": [0, 1]}, "platform.hover", "3 numbers"),
    ({"wind": {"constant": [1, 0, 0], "frequency": 0}}, "platform.wind.frequency", "> 0"),
    ({"fixed_base": "yes"}, "platform.fixed_base", "true or false"),
    ({"start": {"rpy": [0, 0]}}, "platform.start.rpy", "3 numbers"),
])
def test_a_bad_platform_section_is_one_error_naming_the_field(platform, field, words):
    with pytest.raises(StudyFileError) as info:
        parse(_study(platform=platform), "s.yaml")
    assert info.value.field == field and words in info.value.message, str(info.value)


def test_a_platform_study_needs_a_robot_with_a_platform_and_known_flight_gains():
    with pytest.raises(StudyFileError, match=r"platform: the robot paper_arm has no platform"):
        resolve(parse(_study(robot="paper_arm"), "s.yaml"))
    with pytest.raises(StudyFileError, match=r"platform.flight_gains.kx: unknown gain \(did you mean 'k_x'\?\)"):
        resolve(parse(_study(platform={"flight_gains": {"kx": 3}}), "s.yaml"))
    with pytest.raises(StudyFileError, match=r"platform.flight_gains.dt: .*whole multiple of the study's dt"):
        resolve(parse(_study(platform={"flight_gains": {"dt": 0.00025}}), "s.yaml"))
    with pytest.raises(StudyFileError, match=r"platform.flight_gains.k_x: -1 is outside the gain's domain: "
                                             r"expected > 0"):
        resolve(parse(_study(platform={"flight_gains": {"k_x": [4.0, -1.0, 4.0]}}), "s.yaml"))
    with pytest.raises(StudyFileError, match=r"platform.flight_gains.heading_sine_min: 1 is outside the "
                                             r"gain's domain: expected in \(0, 1\)"):
        resolve(parse(_study(platform={"flight_gains": {"heading_sine_min": 1.0}}), "s.yaml"))
    with pytest.raises(StudyFileError, match=r"platform: .*variants and plant changes are not supported"):
        resolve(parse(_study(plant={"mass_scale": 1.3}), "s.yaml"))


# ---- the coupled loop --------------------------------------------------------------------------

@needs_cc
@pytest.mark.parametrize("law", ["computed_torque", "bfasmc_nn"])
def test_the_c_and_python_coupled_loops_agree(law):
    """0.1 s of Case A on the platform with a wind gust, the flight controller at its own
    500 Hz (every 20th period) with its integral action on: the same operations in both backends;
    the difference is the order of floating-point sums (numpy vs C loops), amplified at most by
    the closed loop's stiffness over 1000 steps."""
    platform = PlatformSettings(hover=(0.0, 0.0, 1.5), wind_constant=(2.0, -1.0, 0.5),
                                flight_gains={"k_i": 2.0, "k_I": 0.5})
    plan = resolve(aerial(duration=0.1, platform=platform))
    scenario = plan.scenarios[0]
    runs = {backend: simulate(scenario, law, Settings(dt=plan.study.dt, backend=backend, gains="robot"),
                              params=plan.params["robot"][law]) for backend in ("python", "c")}
    py, c = runs["python"], runs["c"]
    assert c.steps_done == py.steps_done == 1000
    assert np.all(py.aerial["thrust"][1:20] == py.aerial["thrust"][0])      # held between flight steps
    assert np.any(py.aerial["thrust"][20] != py.aerial["thrust"][0])
    np.testing.assert_allclose(c.aerial["q"], py.aerial["q"], rtol=0, atol=1e-10)
    np.testing.assert_allclose(c.aerial["v"], py.aerial["v"], rtol=0, atol=1e-8)
    np.testing.assert_allclose(c.tau, py.tau, rtol=0, atol=1e-7)
    np.testing.assert_allclose(c.aerial["thrust"], py.aerial["thrust"], rtol=0, atol=1e-7)


@needs_cc
def test_the_fixed_base_twin_is_the_studys_own_fixed_base_run():
    """The second scenario of a platform study is the same study on a fixed base: its metrics
    are those of the study without the platform section, bit for bit."""
    study = aerial(duration=0.5)
    twin = resolve(study).scenarios[1]
    plain = resolve(with_changes(study, platform=None)).scenarios[0]
    settings = Settings(dt=study.dt, backend="c", gains="robot")
    law = "fntsmc_leso"
    params = resolve(study).params["robot"][law]
    assert twin.platform is None
    assert simulate(twin, law, settings, params=params).metrics["joints"] == \
        simulate(plain, law, settings, params=params).metrics["joints"]


@needs_cc
@pytest.mark.parametrize("pose, low, high", [((-math.pi / 2, 0.0), 0.0, 1e-12), ((0.0, 0.0), 0.1, 0.4)])
def test_a_still_arm_offsets_the_platform_only_by_its_centre_of_mass(pose, low, high):
    """The arm held still by PD + gravity (a constant reference, no noise).  Folded, hanging
    under the body origin, its centre of mass is on the thrust axis: the platform stays put to
    rounding.  Stretched forward, its weight is a constant pitch moment that the flight
    controller (no integral action) balances with a steady attitude error, so the platform
    settles some 20 cm away and holds there: the steady offset a fixed base never shows."""
    hold = {"type": "waypoints", "points": [(0.0, list(pose)), (1.0, list(pose))]}
    study = aerial(duration=4.0, reference=hold, initial={"q": list(pose), "dq": [0.0, 0.0]}, disturbances={})
    plan = resolve(study)
    run = simulate(plan.scenarios[0], "pd_gravity", Settings(dt=study.dt, backend="c", gains="robot"),
                   params=plan.params["robot"]["pd_gravity"])
    p, x = run.metrics["platform"], run.aerial["q"][:, 0]
    assert low <= p["drift_max_m"] <= high, p
    assert np.ptp(x[run.t >= 3.0]) <= 0.02 * p["drift_max_m"] + 1e-15     # settled, not drifting away


# ---- the command ---------------------------------------------------------------------------

@needs_cc
def test_simulate_writes_the_coupled_report(tmp_path):
    out = tmp_path / "out"
    assert main(["aerial-case-a", "--duration", "1.2", "--controller", "computed_torque,bfasmc_nn",
                 "--gains", "robot", "--out", str(out)]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    for law in ("computed_torque", "bfasmc_nn"):
        p = metrics["controllers"][law]["platform"]
        assert set(p) >= {"drift_max_m", "drift_rmse_m", "tilt_max_deg", "yaw_error_max_deg"}
        assert metrics["fixed_base"]["controllers"][law]["joints"][0]["rmse"] is not None
        csv = np.loadtxt(out / f"platform_{law}.csv", delimiter=",", skiprows=1)
        drift = np.linalg.norm(csv[:, 1:4] - np.array([0.0, 0.0, 1.5]), axis=1)
        assert math.isclose(drift.max(), p["drift_max_m"], rel_tol=0.05)    # CSV rows are every 1 ms
    text = (out / "report.md").read_text()
    assert "What the hovering assumption leaves out" in text and "drift max [cm]" in text
    for name in ("platform_position.png", "platform_attitude.png"):
        assert (out / name).stat().st_size > 10_000


def test_tune_refuses_a_platform_study_in_one_line(tmp_path, capsys):
    from talon_robotics.runtime.tune.cli import main as tune
    assert tune(["aerial-case-a", "--budget", "4", "--out", str(tmp_path / "t"), "-q"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "platform: tune evaluates the fixed-base loop" in err[0]
    assert not (tmp_path / "t").exists()
