"""The simulation runtime: integrator, backends, trajectories, kinematics, disturbances,
metrics, robustness scenarios and the `simulate` command.  Short horizons throughout.

Every closed-loop test runs on the stand-in PD controller (tests/test_runtime_standin.py),
and on the generated control laws when generated/paper_arm/paper_arm_control.* exist."""
from __future__ import annotations

import json
import math
import shutil
from dataclasses import replace

import numpy as np
import pytest
from support import legacy_scenarios as scenarios
from support.standin import write_standin
from talon_robotics.runtime import (
    closed_loop_c,
    disturbances,
    gains,
    integrate,
    metrics,
    models,
    trajectories,
)
from talon_robotics.runtime.plant import PythonPlant, StickSlip, stick_slip_friction
from talon_robotics.runtime.simulate import Settings, execute, prepare, simulate

PAPER_ARM = models.embedded("paper_arm")
TABLE1 = models.embedded("paper_arm_table1")
REAL_LAWS = list(models.laws(PAPER_ARM))
needs_cc = pytest.mark.skipif(not closed_loop_c.available(), reason="no C compiler")


@pytest.fixture(scope="session")
def standin(tmp_path_factory):
    """A generated/ folder whose paper_arm has the stand-in "pd" law (plus the Table 1 arm)."""
    root = tmp_path_factory.mktemp("generated")
    robot = write_standin(PAPER_ARM, root / "paper_arm")
    shutil.copytree(TABLE1.folder, root / TABLE1.name)
    return robot


@pytest.fixture(scope="session")
def controllers(standin):
    """(robot, law) pairs: the stand-in always, the generated laws when present."""
    return [(standin, "pd")] + [(PAPER_ARM, law) for law in REAL_LAWS]


def _by_key(items, key):
    return next(s for s in items if s.key == key)


def short(scenario, robot, duration):
    return replace(scenario, robot=robot, duration=duration)


# --- plant and integrator ---------------------------------------------------------------

def test_runtime_never_imports_sympy_or_derive():
    import subprocess
    import sys
    code = ("import sys, talon_robotics.runtime.cli, talon_robotics.runtime.closed_loop_c, talon_robotics.runtime.simulate; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'sympy' or m.startswith('talon_robotics.derive')))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                            cwd=models.ROOT)
    assert result.stdout.strip() == "[]"


def test_generated_friction_is_what_the_plant_swaps_out():
    """The plant replaces Fv dq + Fc sign(dq) of the generated model: check that is what it has."""
    model, data = models.python_model(PAPER_ARM), models.robot_data(PAPER_ARM.robot_file)
    for dq in ([0.3, -0.2], [0.0, 1e-9], [-5.0, 0.0]):
        expected = data.viscous * np.array(dq) + data.coulomb * np.sign(dq)
        np.testing.assert_allclose(model.friction_torque(dq), expected, rtol=0, atol=1e-15)


def test_stick_slip_friction_shape():
    friction = StickSlip.from_robot(PAPER_ARM)
    viscous = models.robot_data(PAPER_ARM.robot_file).viscous
    v = np.linspace(0, 0.5, 5001)
    f = np.array([stick_slip_friction(friction, viscous, [x, x])[0] for x in v])
    assert f[0] == 0.0                                    # continuous through zero
    assert 0.95 * friction.static[0] < f.max() <= friction.static[0]   # break-away peak ~ Fs
    fast = stick_slip_friction(friction, viscous, [2.0, -2.0])
    np.testing.assert_allclose(fast, viscous * [2.0, -2.0] + np.array(friction.coulomb) * [1, -1], atol=1e-12)


def test_plant_acceleration_matches_the_model_with_swapped_friction():
    friction = StickSlip.from_robot(PAPER_ARM)
    plant = PythonPlant(PAPER_ARM, friction)
    model = models.python_model(PAPER_ARM)
    data = models.robot_data(PAPER_ARM.robot_file)
    q, dq, u = np.array([0.3, -0.7]), np.array([0.02, -1.5]), np.array([0.4, -0.1])
    expected = np.linalg.solve(model.mass_matrix(q), u - model.coriolis_matrix(q, dq) @ dq
                               - model.gravity_torque(q) - stick_slip_friction(friction, data.viscous, dq))
    np.testing.assert_allclose(plant.acceleration(q.tolist(), dq.tolist(), u.tolist()), expected, rtol=1e-12)


def test_casadi_functions_match_the_generated_python():
    functions = models.casadi_functions(PAPER_ARM)
    q, dq, tau = [0.3, -0.7], [0.2, -1.5], [0.4, -0.1]
    expected = models.python_model(PAPER_ARM).forward_dynamics(q, dq, tau)
    np.testing.assert_allclose(np.array(functions["forward_dynamics"](q, dq, tau)).ravel(), expected, rtol=1e-12)


def test_rk4_against_the_adaptive_reference(standin):
    """Per control period, from the same state and held torque: RK4 (10 steps of 0.1 ms) vs
    DOP853 at rtol 1e-11.  Away from velocity reversals the error is at rounding level; where
    a joint crosses the friction band (|dq| < a few eps) it is larger but still small."""
    scenario = short(scenarios.case_a(), standin, 0.5)
    settings = Settings(dt=1e-3)
    run = simulate(scenario, "pd", settings)
    inputs, plant_robot = prepare(scenario, "pd", settings)
    plant = PythonPlant(plant_robot, inputs.friction)
    u = (run.tau_applied + inputs.torque).tolist()
    smooth, reversal = [], []
    eps = inputs.friction.smoothing_velocity
    for k in range(0, len(u) - 1, 5):
        q, dq = run.q[k].tolist(), run.dq[k].tolist()
        q_rk4, dq_rk4 = integrate.rk4_period(plant.acceleration, q, dq, u[k], settings.dt, 10)
        q_ref, dq_ref = integrate.adaptive_period(plant.acceleration, q, dq, u[k], settings.dt)
        error = max(np.max(np.abs(np.subtract(q_rk4, q_ref))), np.max(np.abs(np.subtract(dq_rk4, dq_ref))))
        start, end = np.array(dq), np.array(dq_ref)
        near_band = np.any(start * end <= 0) or np.min(np.abs(np.concatenate([start, end]))) < 20 * eps
        (reversal if near_band else smooth).append(error)
    assert smooth and max(smooth) < 1e-9
    assert not reversal or max(reversal) < 1e-2


def test_closed_loop_rk4_against_closed_loop_adaptive(standin):
    """The same closed loop with the adaptive integrator: metrics agree closely."""
    scenario = short(scenarios.case_a(), standin, 0.3)
    rk4 = simulate(scenario, "pd", Settings(dt=1e-3, backend="python"))
    reference = simulate(scenario, "pd", Settings(dt=1e-3, backend="python", integrator="adaptive"))
    assert np.max(np.abs(rk4.q - reference.q)) < 1e-4
    for a, b in zip(rk4.metrics["joints"], reference.metrics["joints"]):
        assert a["rmse"] == pytest.approx(b["rmse"], rel=1e-3)


# --- backends ---------------------------------------------------------------------------

def _both_backends(base, robot, law, duration, seed=3):
    scenario = short(base, robot, duration)
    settings = Settings(dt=1e-4, seed=seed)
    inputs, plant = prepare(scenario, law, settings)
    c = execute(inputs, scenario, law, plant, settings)
    py = execute(inputs, scenario, law, plant, replace(settings, backend="python"))
    assert c.steps_done == py.steps_done == inputs.steps
    return c, py


BACKEND_CASES = {"case-a": lambda: scenarios.case_a(), "case-b": lambda: scenarios.case_b(),
                 "dropout": lambda: _by_key(scenarios.robustness(dropout_start=0.02), "dropout 50 ms")}
# Laws without switching or saturation chatter, whose C and Python agree to the last bit.


@needs_cc
@pytest.mark.parametrize("case", list(BACKEND_CASES))
def test_backends_agree(controllers, case):
    """The whole loop in C and in Python, same inputs, free-running over 1 s: the runtime's
    part (plant, friction, RK4, noise, saturation, NaN hold) and the generated code are the
    same arithmetic in both (the printers emit the same operations in the same order), so
    every controller gives the same torques to the last bit.  The switching laws amplify any
    last-bit difference into a torque flip within about 0.06 s, so this is a sharp check."""
    for robot, law in controllers:
        c, py = _both_backends(BACKEND_CASES[case](), robot, law, 1.0)
        np.testing.assert_array_equal(c.tau, py.tau, err_msg=f"{law} torques")
        np.testing.assert_array_equal(c.q, py.q, err_msg=f"{law} q")
        for name, value in py.final_state.items():
            np.testing.assert_allclose(c.final_state[name], value, rtol=1e-9, atol=1e-9, err_msg=f"{law}.{name}")


@needs_cc
@pytest.mark.parametrize("case", list(BACKEND_CASES))
def test_backends_agree_step_by_step(controllers, case):
    """Lockstep over 1 s: the Python controller is fed the measurements of the C run (true
    state from C + the same noise) and must give the C run's torques to 1e-9 N m at every
    step; the Python RK4 from C's state with C's torque must land on C's next state.  This
    checks both halves of every step without the closed loop's amplification."""
    for robot, law in controllers:
        scenario = short(BACKEND_CASES[case](), robot, 1.0)
        settings = Settings(dt=1e-4, seed=3)
        inputs, plant_robot = prepare(scenario, law, settings)
        c = execute(inputs, scenario, law, plant_robot, settings)
        control = models.python_control(robot)
        reset, step = getattr(control, f"{law}_reset"), getattr(control, f"{law}_step")
        measured_q, measured_dq = c.q[:-1] + inputs.noise_q, c.dq[:-1] + inputs.noise_dq
        state = reset(inputs.params, measured_q[0], measured_dq[0])
        taus = []
        for k in range(inputs.steps):
            state, tau = step(inputs.params, state, k * settings.dt, measured_q[k], measured_dq[k],
                              inputs.qr[k], inputs.dqr[k], inputs.ddqr[k])
            taus.append(tau)
        np.testing.assert_allclose(np.array(taus), c.tau, rtol=0, atol=1e-9, err_msg=f"{law} torques")
        plant = PythonPlant(plant_robot, inputs.friction)
        u = np.clip(c.tau, -inputs.plant_limit, inputs.plant_limit) + inputs.torque
        for k in range(0, inputs.steps, 97):
            q, dq = integrate.rk4_period(plant.acceleration, c.q[k].tolist(), c.dq[k].tolist(), u[k].tolist(),
                                         settings.dt, settings.rk4_substeps)
            np.testing.assert_array_equal(q + dq, c.q[k + 1].tolist() + c.dq[k + 1].tolist())
        if case == "dropout":
            assert state["faults"] == c.final_state["faults"] == 500    # 50 ms at 0.1 ms, all held


# --- trajectories and kinematics ---------------------------------------------------------

def _finite_difference(values, dt):
    return np.gradient(values, dt, axis=0)


def test_case_a_reference():
    t = np.arange(0, 2, 1e-4)
    ref = scenarios.case_a_reference(t)
    np.testing.assert_allclose(ref.q[0], [0.0, 1.0])                       # 57.3 deg = 1 rad amplitude
    np.testing.assert_allclose(ref.q[5000], [1.0, 0.0], atol=1e-12)        # t = 0.5 s
    np.testing.assert_allclose(_finite_difference(ref.q, 1e-4)[1:-1], ref.dq[1:-1], atol=1e-6)
    np.testing.assert_allclose(_finite_difference(ref.dq, 1e-4)[1:-1], ref.ddq[1:-1], atol=1e-5)


def test_cycloid_end_points_velocities_and_accelerations():
    q0, qf, te = np.array([0.1, -0.4]), np.array([0.7, 1.3]), 5.0
    t = np.linspace(0, te, 50001)
    ref = trajectories.cycloid(t, q0, qf, te)
    np.testing.assert_allclose(ref.q[0], q0, atol=1e-15)
    np.testing.assert_allclose(ref.q[-1], qf, atol=1e-15)
    for row in (0, -1):
        np.testing.assert_allclose(ref.dq[row], 0.0, atol=1e-15)
        np.testing.assert_allclose(ref.ddq[row], 0.0, atol=1e-12)
    dt = t[1] - t[0]
    np.testing.assert_allclose(_finite_difference(ref.q, dt)[1:-1], ref.dq[1:-1], atol=1e-7)
    np.testing.assert_allclose(_finite_difference(ref.dq, dt)[1:-1], ref.ddq[1:-1], atol=1e-6)
    np.testing.assert_allclose(ref.dq[len(t) // 2], 2 * (qf - q0) / te)    # peak speed at te/2
    held = trajectories.cycloid(np.array([te + 1.0]), q0, qf, te)
    np.testing.assert_allclose(held.q[0], qf, atol=1e-15)
    assert not held.dq.any() and not held.ddq.any()


def test_case_b_end_points():
    start, goal = scenarios.case_b_end_points()
    np.testing.assert_allclose(trajectories.tip_position(TABLE1, start)[:2], [0.509, 0.0], atol=1e-12)
    np.testing.assert_allclose(trajectories.tip_position(TABLE1, goal)[:2], scenarios.CASE_B_TARGET, atol=1e-12)
    np.testing.assert_allclose(np.degrees(goal), [19.0, 96.2], atol=0.05)   # paper-notes.md
    assert goal[1] > 0                                                       # elbow up
    assert np.degrees(goal.sum()) == pytest.approx(115.0, abs=0.5)           # stated orientation
    ref = scenarios.case_b().reference(np.array([0.0, scenarios.CASE_B_DURATION]))
    np.testing.assert_allclose(ref.q, [start, goal], atol=1e-15)


def test_workspace_sampler_bounds():
    q, tips = trajectories.sample_workspace(TABLE1, 10_000, seed=1)
    data = models.robot_data(TABLE1.robot_file)
    assert q.shape == (10_000, 2) and tips.shape == (10_000, 3)
    assert np.all(q >= data.q_min) and np.all(q <= data.q_max)
    spread = (q.max(axis=0) - q.min(axis=0)) / (data.q_max - data.q_min)
    assert np.all(spread > 0.99)                                             # uniform over the range
    radius = np.hypot(tips[:, 0], tips[:, 1])
    assert np.all(radius <= data.a.sum() + 1e-12)
    assert np.all(radius >= abs(data.a[0] - data.a[1]) - 1e-12)
    np.testing.assert_array_equal(q, trajectories.sample_workspace(TABLE1, 10_000, seed=1)[0])


# --- disturbances -------------------------------------------------------------------------

def test_disturbance_sequences():
    t = np.arange(20_000) * 1e-4
    d = disturbances.Disturbances(q_noise_std=1e-3, dropout=(1.0, 0.05), wind_constant=(0.1, 0.0))
    seq = disturbances.draw(d, t, 2, seed=5)
    assert np.std(seq.torque[:, 1]) == pytest.approx(0.15, rel=0.03)
    assert np.mean(seq.torque[:, 0]) == pytest.approx(0.1, abs=0.005)
    lost = np.isnan(seq.noise_q[:, 0])
    assert lost.sum() == 500 and t[lost][0] == pytest.approx(1.0)
    assert np.array_equal(lost, np.isnan(seq.noise_dq[:, 0]))
    # the torque stream does not depend on whether measurement noise is on
    plain = disturbances.draw(disturbances.Disturbances(wind_constant=(0.1, 0.0)), t, 2, seed=5)
    np.testing.assert_array_equal(plain.torque, seq.torque)


# --- metrics ------------------------------------------------------------------------------

def test_metrics_against_hand_computed_values():
    dt = 0.5
    t = np.array([0.0, 0.5, 1.0, 1.5])
    e = np.array([0.4, -0.02, 0.003, -0.004])
    tau = np.array([1.0, -1.0, 0.5, 0.5])
    dq = np.array([2.0, 1.0, 0.0, -4.0])
    m = metrics.joint_metrics(t, e, tau, dq, dt, tau_max=1.0)
    assert m["rmse"] == pytest.approx(math.sqrt((0.16 + 0.0004 + 0.000009 + 0.000016) / 4))
    assert m["rmse_after_1s"] == pytest.approx(math.sqrt((0.000009 + 0.000016) / 2))
    assert m["max_abs_e_after_1s"] == pytest.approx(0.004)
    assert m["settling_time"] == 1.0                    # |e| <= 0.01 from t = 1 s on
    assert m["peak_abs_tau"] == 1.0
    assert m["tau_variation_per_s"] == pytest.approx((2.0 + 1.5 + 0.0) / 2.0)
    assert m["energy"] == pytest.approx((2.0 + 1.0 + 0.0 + 2.0) * 0.5)
    assert m["saturated_fraction"] == 0.5


def test_settling_time_edges():
    t = np.arange(4.0)
    assert metrics.settling_time(t, np.array([0.0, 0.0, 0.0, 0.0])) == 0.0
    assert metrics.settling_time(t, np.array([0.0, 0.0, 0.0, 0.5])) is None
    assert metrics.settling_time(t, np.array([0.5, np.nan, 0.0, 0.0])) == 2.0


def test_same_seed_same_metrics(standin):
    scenario = short(scenarios.case_a(), standin, 0.5)
    backend = "c" if closed_loop_c.available() else "python"
    first = simulate(scenario, "pd", Settings(dt=1e-3, seed=7, backend=backend)).metrics
    again = simulate(scenario, "pd", Settings(dt=1e-3, seed=7, backend=backend)).metrics
    other = simulate(scenario, "pd", Settings(dt=1e-3, seed=8, backend=backend)).metrics
    strip = lambda m: {k: v for k, v in m.items() if k != "wall_seconds"}  # noqa: E731
    assert strip(first) == strip(again)
    assert strip(first) != strip(other)


# --- robustness ---------------------------------------------------------------------------

@needs_cc
def test_no_controller_produces_nan_in_any_robustness_scenario(controllers):
    """Short horizon (1 s, dropout at 0.5 s); the mass scenarios derive their plants once
    (cached in $TALON_CACHE or ~/.cache/talon)."""
    for scenario in scenarios.robustness(duration=1.0, dropout_start=0.5):
        for robot, law in controllers:
            run = simulate(replace(scenario, robot=robot), law, Settings(dt=1e-4))
            m = run.metrics
            assert not m["nan_torque"] and not m["nan_state"] and not m["blew_up"], (scenario.key, law)
            if scenario.disturbances.dropout:
                assert m["faults"] == 500, (scenario.key, law)


def test_perturbed_plant_is_heavier():
    heavy = models.perturbed(PAPER_ARM, 1.3)
    m_nominal = models.python_model(PAPER_ARM).mass_matrix([0.2, 0.4])
    m_heavy = models.python_model(heavy).mass_matrix([0.2, 0.4])
    np.testing.assert_allclose(m_heavy, 1.3 * m_nominal, rtol=1e-9)   # M is linear in masses and inertias


# --- input gains ---------------------------------------------------------------------------

def test_matched_input_gain_of_the_paper_arm():
    """b0_i = sqrt(g_min_i g_max_i) of diag(M^-1) over the joint-limit box, checked by hand with
    the generated mass_matrix: M depends on q2 only; (M^-1)_11 is smallest at q2 = pi/2 and both
    are largest at the stretched arm q2 = 0 (paper-notes.md: about 280 to 1,800)."""
    model, data = models.python_model(PAPER_ARM), models.robot_data(PAPER_ARM.robot_file)
    matched = gains.matched(PAPER_ARM)
    g_min, g_max, b0 = matched["diag_Minv_min"], matched["diag_Minv_max"], matched["b0"]
    np.testing.assert_array_equal(b0, np.sqrt(g_min * g_max))
    np.testing.assert_array_equal(matched["delta_m"], 1.0 / b0)
    assert np.all(g_min < b0) and np.all(b0 < g_max)
    g = lambda q: np.diag(np.linalg.inv(model.mass_matrix(q)))  # noqa: E731
    np.testing.assert_allclose(g_max, g([0.3, 0.0]), rtol=1e-12)            # on the grid (odd count)
    np.testing.assert_allclose(g_min[0], g([-1.0, np.pi / 2])[0], rtol=1e-3)  # grid step 0.026 rad
    scan = np.array([g([0.0, x]) for x in np.linspace(data.q_min[1], data.q_max[1], 20001)])
    np.testing.assert_allclose(g_min, scan.min(axis=0), rtol=1e-3)
    np.testing.assert_allclose(g_max, scan.max(axis=0), rtol=1e-12)
    for q in np.random.default_rng(1).uniform(data.q_min, data.q_max, (50, 2)):
        assert np.all(g_min * (1 - 1e-3) <= g(q)) and np.all(g(q) <= g_max * (1 + 1e-12))
    assert 270 < g_min.min() < 290 and 1750 < g_max.max() < 1850


def test_gain_sets_change_only_b0_and_delta_m():
    scenario = short(scenarios.case_a(), PAPER_ARM, 0.01)
    matched = gains.matched(PAPER_ARM)
    for law, field in (("fntsmc_leso", "b0"), ("ladrc", "b0"), ("bfasmc_nn", "delta_m")):
        paper = prepare(scenario, law, Settings(gains="paper"))[0].params
        ours = prepare(scenario, law, Settings(gains="matched"))[0].params
        assert list(paper) == list(ours)                     # same order: the C struct layout
        np.testing.assert_array_equal(paper[field], [60.0, 60.0] if field == "b0" else [1 / 60, 1 / 60])
        np.testing.assert_array_equal(ours[field], matched[field])
        for name in paper:
            if name != field:
                np.testing.assert_array_equal(paper[name], ours[name], err_msg=name)
    ct = prepare(scenario, "computed_torque", Settings(gains="matched"))[0].params
    assert all(np.array_equal(v, prepare(scenario, "computed_torque", Settings())[0].params[k]) for k, v in ct.items())


def test_cli_gains_matched_runs_and_records_the_values(tmp_path):
    from talon_robotics.runtime import cli
    out = tmp_path / "m"
    assert cli.main(["case-a", "--gains", "matched", "--controller", "fntsmc_leso,bfasmc_nn", "--backend", "python",
                     "--duration", "0.2", "--out", str(out)]) == 0
    data = json.loads((out / "metrics.json").read_text())
    recorded = data["settings"]["input_gains"]
    matched = gains.matched(PAPER_ARM)
    assert data["settings"]["gains"] == recorded["set"] == "matched"
    for name in ("b0", "delta_m", "diag_Minv_min", "diag_Minv_max"):
        np.testing.assert_allclose(recorded[name], matched[name], rtol=1e-15)
    params = data["settings"]["controller_params"]
    np.testing.assert_allclose(params["fntsmc_leso"]["b0"], matched["b0"], rtol=1e-15)
    np.testing.assert_allclose(params["bfasmc_nn"]["delta_m"], matched["delta_m"], rtol=1e-15)
    report = (out / "report.md").read_text()
    assert "(matched input gains" in report.splitlines()[0]
    assert "input gains: **matched**" in report and f"{matched['b0'][0]:.4g}" in report
    assert "The paper's claims beside this project's numbers" in report
    assert not (out / "matched").exists()


# --- the command --------------------------------------------------------------------------

def test_cli_writes_the_files(standin, tmp_path, monkeypatch):
    from talon_robotics.runtime import cli
    monkeypatch.setenv("TALON_GENERATED", str(standin.folder.parent))
    law = "pd"
    out_a, out_b = tmp_path / "a", tmp_path / "b"
    assert cli.main(["case-a", "--controller", law, "--duration", "1.5", "--dt", "1e-3", "--out", str(out_a)]) == 0
    assert cli.main(["case-b", "--controller", law, "--duration", "0.5", "--dt", "1e-3", "--samples", "300",
                     "--out", str(out_b)]) == 0
    for out in (out_a, out_b):
        for name in ("metrics.json", "report.md", f"timeseries_{law}.csv", "q1.png", "e2.png", "tau1.png"):
            assert (out / name).stat().st_size > 0, name
        data = json.loads((out / "metrics.json").read_text())
        joint = data["controllers"][law]["joints"][0]
        assert set(joint) >= {"rmse", "rmse_after_1s", "max_abs_e_after_1s", "settling_time", "peak_abs_tau",
                              "tau_variation_per_s", "energy"}
        assert data["settings"]["seed"] == 0 and data["settings"]["control_period_s"] == 1e-3
    for name in ("workspace.png", "planned_trajectory.png", "arm_frames.png"):
        assert (out_b / name).exists(), name
    rows = np.loadtxt(out_a / f"timeseries_{law}.csv", delimiter=",", skiprows=1)
    assert rows.shape == (1500, 11)
    report = (out_a / "report.md").read_text()
    assert "![q1](q1.png)" in report
    # the study's gains [paper, robot]: paper first, the robot set's run in robot/ and in the same report
    assert report.index("## With the paper's gains") < report.index("## With the gains derived from the robot")
    assert "![q1](robot/q1.png)" in report
    for out in (out_a, out_b):
        data = json.loads((out / "metrics.json").read_text())
        assert data["settings"]["input_gains"]["set"] == "paper"
        assert data["other_gain_sets"]["robot"]["settings"]["input_gains"]["set"] == "robot"
        assert (out / "robot" / "metrics.json").exists() and (out / "robot" / "q1.png").exists()


@pytest.mark.parametrize("option, value", [("--dt", "nan"), ("--dt", "-0.0001"), ("--dt", "inf"),
                                           ("--duration", "0"), ("--samples", "-5")])
def test_cli_refuses_non_physical_settings(option, value, capsys):
    """A NaN, infinite, zero or negative setting: argparse's one-line error, exit 2."""
    from talon_robotics.runtime.cli import main
    with pytest.raises(SystemExit) as stop:
        main(["case-a", option, value])
    assert stop.value.code == 2
    assert "expected a finite value > 0" in capsys.readouterr().err
