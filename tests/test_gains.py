"""Robot-aware default gains (derive/control/gains.py, docs/gains.md), the input-gain warning,
`derive --controllers` and `--out` with several robots, the PD + gravity law, and the integer
counters of the controller state.

The closed-loop acceptance of issue 8: with the robot set (what X_init returns), on
tests/robots/chain3_standard.yaml, every law tracks a 0.5 Hz, 0.3 rad sinusoid on every joint
without sitting on its torque limit (observed: 0 % of the samples for every law; RMSE after
1 s: computed torque ~2e-6, FNTSMC-LESO ~1e-6, LADRC ~1.5e-4, BFASMC-NN ~2.4e-3, PD + G ~2e-3
rad), the plant being the generated forward dynamics under RK4 with the torque held.
"""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from support.harness import ROOT, CModule, import_by_path
from support.reference import PinocchioReference
from talon_robotics.derive import cli as derive_cli
from talon_robotics.derive.control import gains, registry
from talon_robotics.derive.control.law import COUNT_MAX
from talon_robotics.derive.input.robot import DEFAULT_ROBOT, load_robot
from talon_robotics.runtime.integrate import rk4_period

CHAIN3 = ROOT / "tests" / "robots" / "chain3_standard.yaml"
LAW_NAMES = [entry.name for entry in registry.laws()]
SHARED = {"dt", "tau_max"}


def control_module(generated):
    name = generated.name
    return import_by_path(generated.folder / f"{name}_control.py", f"{name}_control")


@pytest.fixture(scope="module")
def paper(generated_robots):
    generated = generated_robots(DEFAULT_ROBOT)
    return generated, control_module(generated)


@pytest.fixture(scope="module")
def chain3(generated_robots):
    generated = generated_robots(CHAIN3)
    return generated, generated.python(), control_module(generated)


# ---- the ranges the rule reads --------------------------------------------------------------

@pytest.mark.parametrize("path", [DEFAULT_ROBOT, CHAIN3], ids=["paper_arm", "chain3"])
def test_input_gain_range_is_diag_minv_over_the_joint_box_by_pinocchio(generated_robots, path):
    """INPUT_GAIN_RANGE against Pinocchio's M(q) on the same grid of the joint-limit box."""
    generated = generated_robots(path)
    control = control_module(generated)
    robot, reference = load_robot(path), PinocchioReference(load_robot(path))
    grid, k = gains.joint_box_grid(robot)
    g = np.array([np.diag(np.linalg.inv(reference.mass_matrix(q))) for q in grid])
    G = np.array([np.abs(reference.gravity_torque(q)) for q in grid])
    info = control.INPUT_GAIN_RANGE
    assert info["grid_points_per_joint"] == k and k % 2 == 1
    # written to 10 significant digits (byte-identical files across libm and LAPACK builds)
    np.testing.assert_allclose(info["diag_Minv_min"], g.min(axis=0), rtol=1e-9)
    np.testing.assert_allclose(info["diag_Minv_max"], g.max(axis=0), rtol=1e-9)
    ranges = robot_ranges(generated)
    np.testing.assert_allclose(ranges.gravity_max, G.max(axis=0), rtol=1e-10)
    assert "sqrt(g_min_i g_max_i)" in info["rule"]


@pytest.mark.parametrize("path", [CHAIN3, ROOT / "tests" / "robots" / "puma560.yaml"], ids=["chain3", "puma560"])
def test_ranges_over_the_joints_read_are_the_ranges_over_the_whole_grid(generated_robots, path):
    """robot_ranges evaluates M(q) and G(q) only where the joints they read vary (no
    fixed-base arm's M reads the first joint): the same numbers, bit for bit, as over the
    whole grid of the joint-limit box."""
    generated = generated_robots(path)
    programs = {p.spec.name: p for p in generated.result.programs}
    M, G = programs["mass_matrix"], programs["gravity_torque"]
    assert 0 not in gains.inputs_read(M) and gains.inputs_read(M) | gains.inputs_read(G)
    robot, n = generated.robot, generated.robot.dof
    grid, k = gains.joint_box_grid(robot)
    assert len(gains.over_grid(M, gains.joint_box_axes(robot)[0])) == k ** len(gains.inputs_read(M))
    M_all = gains.numeric(M)(grid).reshape(-1, n, n)
    g_all = gains.inverse_diagonal(M_all)
    ranges = gains.robot_ranges(robot, M, G)
    np.testing.assert_array_equal(ranges.diag_minv_min, g_all.min(axis=0))
    np.testing.assert_array_equal(ranges.diag_minv_max, g_all.max(axis=0))
    np.testing.assert_array_equal(ranges.diag_m_max, np.diagonal(M_all, axis1=1, axis2=2).max(axis=0))
    np.testing.assert_array_equal(ranges.gravity_max, np.abs(gains.numeric(G)(grid)).max(axis=0))


@pytest.mark.parametrize("n", [1, 2, 3, 7])
def test_inverse_diagonal_is_the_inverse_s_diagonal(n):
    """The batched Cholesky against np.linalg.inv, on matrices as ill-conditioned as a UR5's
    M (eigenvalue ratio down to 1e-5): a few units in the 15th digit at most."""
    rng = np.random.default_rng(n)
    Q, _ = np.linalg.qr(rng.normal(size=(500, n, n)))
    eigenvalues = 10.0 ** rng.uniform(-5, 1, size=(500, n))
    M = Q @ (eigenvalues[:, :, None] * np.swapaxes(Q, 1, 2))
    M = 0.5 * (M + np.swapaxes(M, 1, 2))
    expected = np.diagonal(np.linalg.inv(M), axis1=1, axis2=2)
    np.testing.assert_allclose(gains.inverse_diagonal(M), expected, rtol=1e-10)


def test_inverse_diagonal_of_an_indefinite_batch_is_the_inverse_s():
    """A batch with a matrix that is not positive definite falls back to np.linalg.inv."""
    M = np.array([[[2.0, 0.5], [0.5, 1.0]], [[1.0, 2.0], [2.0, 1.0]]])
    np.testing.assert_allclose(gains.inverse_diagonal(M), np.diagonal(np.linalg.inv(M), axis1=1, axis2=2),
                               rtol=1e-14)


def robot_ranges(generated):
    programs = {p.spec.name: p for p in generated.result.programs}
    return gains.robot_ranges(generated.robot, programs["mass_matrix"], programs["gravity_torque"])


def test_paper_arm_range_matches_the_documented_one(paper):
    """docs/runtime.md: [277.9, 903.5] and [277.8, 1790.5], so b0 = (501.1, 705.3)."""
    info = paper[1].INPUT_GAIN_RANGE
    np.testing.assert_allclose(info["diag_Minv_min"], [277.87, 277.84], atol=0.01)
    np.testing.assert_allclose(info["diag_Minv_max"], [903.52, 1790.52], atol=0.01)
    np.testing.assert_allclose(paper[1].GAIN_SETS["robot"]["ladrc"]["b0"], [501.06, 705.33], atol=0.01)


# ---- the gain sets --------------------------------------------------------------------------

@pytest.mark.parametrize("law", LAW_NAMES)
def test_gain_sets_cover_every_field_and_init_returns_the_robot_set(paper, chain3, law):
    for control in (paper[1], chain3[2]):
        init = getattr(control, f"{law}_init")()
        for set_name in ("robot", "paper"):
            values = control.GAIN_SETS[set_name][law]
            assert set(values) == set(init) - SHARED, (set_name, law)
            for field, value in values.items():
                assert isinstance(value, list if np.ndim(init[field]) else float), (law, field)
                assert all(math.isfinite(x) for x in np.ravel(value)), (law, field)
        for field, value in control.GAIN_SETS["robot"][law].items():
            np.testing.assert_array_equal(np.ravel(init[field]), np.ravel(value), err_msg=f"{law}.{field}")


def test_paper_set_is_table_2(chain3):
    """Whatever the robot, the `paper` set holds the paper's values (Table 2, controllers.md)."""
    paper_set = chain3[2].GAIN_SETS["paper"]
    assert paper_set["ladrc"]["b0"] == [60.0] * 3 and paper_set["ladrc"]["wo"] == [300.0] * 3
    assert paper_set["ladrc"]["wc"] == [1000.0] * 3
    assert paper_set["fntsmc_leso"]["k1"] == [1000.0] * 3 and paper_set["fntsmc_leso"]["k2"] == [200.0] * 3
    assert paper_set["bfasmc_nn"]["delta_m"] == [1.0 / 60.0] * 3 and paper_set["bfasmc_nn"]["w_max"] == 10.0
    assert paper_set["computed_torque"]["wn"] == [50.0] * 3


def test_robot_set_follows_the_stated_rule(chain3):
    """The rule of docs/gains.md, recomputed from the ranges and the robot file's limits."""
    generated, _, control = chain3
    r = robot_ranges(generated)
    limits = np.array([j.limits.torque for j in generated.robot.joints])
    dt, E = 1e-4, gains.DESIGN_ERROR
    b0 = np.sqrt(r.diag_minv_min * r.diag_minv_max)
    headroom = limits - r.gravity_max
    assert np.all(headroom > 0.5 * limits), "chain3's gravity leaves most of each limit"
    robot = control.GAIN_SETS["robot"]
    wc = np.minimum(np.sqrt(b0 * headroom / E), gains.W_CAP / dt)
    np.testing.assert_allclose(robot["ladrc"]["b0"], b0, rtol=1e-9)
    np.testing.assert_allclose(robot["bfasmc_nn"]["delta_m"], 1 / b0, rtol=1e-9)
    np.testing.assert_allclose(robot["ladrc"]["wc"], wc, rtol=1e-9)
    np.testing.assert_allclose(robot["ladrc"]["wo"], gains.OBSERVER_RATIO * wc, rtol=1e-9)
    np.testing.assert_allclose(robot["fntsmc_leso"]["k1"], wc ** 2 / 2, rtol=1e-9)
    wn = np.sqrt(headroom / (r.diag_m_max * E))
    np.testing.assert_allclose(robot["computed_torque"]["wn"], wn, rtol=1e-9)
    np.testing.assert_allclose(robot["pd_gravity"]["kp"], headroom / E, rtol=1e-9)
    # the torque-valued BFASMC-NN gains scale from the paper's 2 N m arm
    np.testing.assert_allclose(robot["bfasmc_nn"]["L"], 0.1 * limits / 2.0, rtol=1e-9)


def test_unlimited_joints_get_finite_gains():
    ranges = gains.RobotRanges(np.array([1.0, 10.0]), np.array([4.0, 40.0]), np.array([1.0, 0.1]),
                               np.array([5.0, 0.0]), 3)
    design = gains.design(ranges, [1e30, 1e30], 1e-4)
    for values in (design.wc, design.wo, design.wn, design.headroom, design.torque_scale):
        assert np.all(np.isfinite(values)) and np.all(values > 0)
    assert np.all(design.wc <= gains.W_CAP / 1e-4 * (1 + 1e-12))


# ---- the warning ----------------------------------------------------------------------------

def test_warning_for_the_paper_set_on_the_paper_arm_only(paper):
    generated = paper[0]
    lines = generated.result.warnings
    assert len(lines) == 3 and all("gain set paper" in line for line in lines), lines
    ladrc = next(line for line in lines if " ladrc " in line)
    assert ladrc == "paper_arm: gain set paper: ladrc b0 = 60 is 4.6x below diag(M^-1) min 277.9 (joint 1)"
    assert any("bfasmc_nn delta_m = 0.01667 (1/delta_m = 60)" in line for line in lines), lines


def test_warning_threshold_is_3x():
    ranges = gains.RobotRanges(np.array([100.0]), np.array([200.0]), np.array([1.0]), np.array([0.0]), 3)
    sets = {"s": {"a": {"b0": [34.0]}, "b": {"b0": [33.0]}, "c": {"delta_m": [1 / 601.0]},
                  "d": {"delta_m": [1 / 599.0]}, "e": {"kp": [1.0]}}}
    lines = gains.input_gain_warnings("r", sets, ranges)
    assert [line.split(":")[2].split()[0] for line in lines] == ["b", "c"], lines
    assert "3.0x above diag(M^-1) max 200 (joint 1)" in lines[1]


def derive(capsys, *args):
    """The `derive` command's main in this process (the command as a process, its exit status
    and streams, is test_robot_file's test_cli_subprocess_exit_status): status, stdout, stderr."""
    status = derive_cli.main([str(a) for a in args])
    out, err = capsys.readouterr()
    return SimpleNamespace(returncode=status, stdout=out, stderr=err)


def test_cli_prints_the_warning_and_honours_controllers(tmp_path, capsys):
    done = derive(capsys, DEFAULT_ROBOT, "--controllers", "computed_torque,pd_gravity", "--out", tmp_path / "o")
    assert done.returncode == 0, done.stderr
    assert "derive: warning:" not in done.stderr    # the laws with an input gain were not asked for
    control = import_by_path(tmp_path / "o" / "paper_arm_control.py", "paper_arm_control_subset")
    assert list(control.LAWS) == ["computed_torque", "pd_gravity"]
    assert set(control.GAIN_SETS["robot"]) == {"computed_torque", "pd_gravity"}
    done = derive(capsys, DEFAULT_ROBOT, "--controllers", "ladrc", "--out", tmp_path / "p")
    warnings = [line for line in done.stderr.splitlines() if line.startswith("derive: warning: ")]
    assert done.returncode == 0 and len(warnings) == 1 and "ladrc b0 = 60" in warnings[0], done.stderr


@pytest.mark.parametrize("names, hint", [("computed_torqe", "did you mean 'computed_torque'?"),
                                         ("ladrc,pid", "unknown controller 'pid'"), (",", "no controller")])
def test_cli_unknown_controller_is_one_line_exit_2_nothing_written(tmp_path, names, hint, capsys):
    done = derive(capsys, DEFAULT_ROBOT, "--controllers", names, "--out", tmp_path / "o")
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.count("\n") == 1 and done.stderr.startswith("derive: error: --controllers: "), done.stderr
    assert hint in done.stderr
    assert not (tmp_path / "o").exists()


def test_cli_out_with_several_robots_writes_each_into_its_folder(tmp_path, capsys):
    done = derive(capsys, "--out", tmp_path / "all", "--controllers", "pd_gravity", "-q")
    assert done.returncode == 0, done.stderr
    for name in ("paper_arm", "paper_arm_table1"):
        assert (tmp_path / "all" / name / f"{name}_model.py").is_file()
        assert (tmp_path / "all" / name / f"{name}_control.c").is_file()


# ---- PD + gravity ---------------------------------------------------------------------------

def test_pd_gravity_is_gravity_minus_pd_by_pinocchio(chain3):
    """tau = G(q) - Kp e - Kd e' with Pinocchio's G, inside the limits (no friction term)."""
    generated, _, control = chain3
    reference = PinocchioReference(generated.robot)
    rng = np.random.default_rng(5)
    params = control.pd_gravity_init()
    for _ in range(20):
        q, dq, qr, dqr = (rng.uniform(-1, 1, 3) for _ in range(4))
        state = control.pd_gravity_reset(params, q, dq)
        _, tau = control.pd_gravity_step(params, state, 0.0, q, dq, qr, dqr, np.zeros(3))
        expected = reference.gravity_torque(q) - params["kp"] * (q - qr) - params["kd"] * (dq - dqr)
        expected = np.clip(expected, -params["tau_max"], params["tau_max"])
        np.testing.assert_allclose(tau, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())


def test_pd_gravity_holds_a_pose_against_gravity(chain3):
    """At rest on the set-point the torque is exactly the gravity torque."""
    generated, model, control = chain3
    params = control.pd_gravity_init()
    q = np.array([0.4, -0.7, 1.1])
    _, tau = control.pd_gravity_step(params, control.pd_gravity_reset(params, q, 0 * q), 0.0,
                                     q, 0 * q, q, 0 * q, 0 * q)
    np.testing.assert_allclose(tau, model.gravity_torque(q), rtol=1e-13)


# ---- closed loop with the robot set (issue 8's acceptance) ----------------------------------

AMPLITUDE, FREQUENCY, SECONDS = 0.3, 0.5, 2.0


def sinusoid(t, n):
    w = 2 * math.pi * FREQUENCY
    return (np.full(n, AMPLITUDE * math.sin(w * t)), np.full(n, AMPLITUDE * w * math.cos(w * t)),
            np.full(n, -AMPLITUDE * w * w * math.sin(w * t)))


def closed_loop(model, control, law):
    """From the reference at t = 0 at rest; generated forward dynamics, RK4, torque held."""
    params = getattr(control, f"{law}_init")()
    step, dt, n = getattr(control, f"{law}_step"), params["dt"], model.DOF
    q, dq = sinusoid(0.0, n)[0], np.zeros(n)
    state = getattr(control, f"{law}_reset")(params, q, dq)

    def acceleration(q, dq, u):
        return list(model.forward_dynamics(np.array(q), np.array(dq), np.array(u)))
    steps = int(round(SECONDS / dt))
    errors, torques = np.zeros((steps, n)), np.zeros((steps, n))
    for k in range(steps):
        qr, dqr, ddqr = sinusoid(k * dt, n)
        state, tau = step(params, state, k * dt, q, dq, qr, dqr, ddqr)
        errors[k], torques[k] = q - qr, tau
        q, dq = (np.array(x) for x in rk4_period(acceleration, list(q), list(dq), list(tau), dt, 1))
    late = np.arange(steps) * dt >= 1.0
    rmse = np.sqrt(np.mean(errors[late] ** 2, axis=0))
    saturated = np.mean(np.abs(torques) >= params["tau_max"] * (1 - 1e-12), axis=0)
    return rmse, saturated, state


# RMSE after 1 s [rad]: the 1e-2 for computed torque and PD + G; for the others a
# bound a few times the observed value (module docstring), so a regression shows.
ACCEPTANCE = {"computed_torque": 1e-2, "pd_gravity": 1e-2, "fntsmc_leso": 1e-4, "ladrc": 1e-3,
              "bfasmc_nn": 1e-2}


@pytest.mark.parametrize("law", LAW_NAMES)
def test_robot_set_tracks_a_sinusoid_on_chain3_off_the_torque_limits(chain3, law):
    _, model, control = chain3
    rmse, saturated, state = closed_loop(model, control, law)
    assert np.all(saturated <= 0.2), f"{law}: at its torque limit {100 * saturated} % of the run"
    assert np.all(rmse < ACCEPTANCE.get(law, 1e-2)), f"{law}: RMSE after 1 s {rmse} rad"
    assert state["faults"] == 0


# ---- integer counters -----------------------------------------------------------------------

def test_counters_are_int32_in_c_and_count_past_2_24_in_float(paper):
    generated, control = paper
    header = (generated.folder / "paper_arm_control.h").read_text()
    for field in ("int32_t faults;", "int32_t phase[2];", "int32_t violations[2];"):
        assert field in header
    c = CModule(generated, "control", single=True)
    params = control.bfasmc_nn_init()
    q, ref = np.array([0.1, 0.2]), np.zeros(2)
    state = control.bfasmc_nn_reset(params, q, q * 0)
    for start, expected in ((2 ** 24 + 1, 2 ** 24 + 2), (COUNT_MAX - 1, COUNT_MAX), (COUNT_MAX, COUNT_MAX)):
        state["faults"] = start
        for step in (control.bfasmc_nn_step, lambda *a: c.call("bfasmc_nn_step", *a)):
            after, _ = step(params, state, 0.0, np.array([np.nan, 0.2]), q * 0, ref, ref, ref)
            assert after["faults"] == expected and isinstance(after["faults"], int), (start, after["faults"])
