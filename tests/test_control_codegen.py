"""Generated controllers: the C and the Python give the same torques, step by step, along a
closed-loop run of Case A on the paper arm; the C builds cleanly in double and float."""
import numpy as np
import pytest
from support.harness import STRICT_FLAGS, CModule, import_by_path
from support.numeric import rk4_step
from talon_robotics.derive.control import registry
from talon_robotics.derive.input.robot import DEFAULT_ROBOT

LAWS = tuple(entry.name for entry in registry.laws())


@pytest.fixture(scope="module")
def paper(generated_robots):
    generated = generated_robots(DEFAULT_ROBOT)
    control = import_by_path(generated.folder / "paper_arm_control.py", "paper_arm_control")
    return generated, generated.python(), control, CModule(generated, "control")


def reference(t):
    """Case A: q1r = sin(pi t), q2r = cos(pi t) [rad] and their derivatives."""
    w = np.pi
    return (np.array([np.sin(w * t), np.cos(w * t)]), np.array([w * np.cos(w * t), -w * np.sin(w * t)]),
            np.array([-w * w * np.sin(w * t), -w * w * np.cos(w * t)]))


@pytest.mark.parametrize("law", LAWS)
def test_c_and_python_controllers_give_the_same_torques(paper, law):
    """Closed loop driven by the Python controller (RK4 plant, ZOH torque, seeded torque
    noise); the C controller steps on the same measurements with its own state."""
    _, model, control, c = paper
    params = getattr(control, f"{law}_init")()
    c_params = c.call(f"{law}_init")
    for key in params:
        np.testing.assert_array_equal(np.asarray(params[key]), np.asarray(c_params[key]))
    dt = params["dt"]
    rng = np.random.default_rng(3)
    q, dq = np.radians([2.8, 2.8]), np.zeros(2)
    state_py = getattr(control, f"{law}_reset")(params, q, dq)
    state_c = c.call(f"{law}_reset", params, q, dq)
    worst = 0.0
    for k in range(2000):
        t = k * dt
        qr, dqr, ddqr = reference(t)
        state_py, tau_py = getattr(control, f"{law}_step")(params, state_py, t, q, dq, qr, dqr, ddqr)
        state_c, tau_c = c.call(f"{law}_step", params, state_c, t, q, dq, qr, dqr, ddqr)
        worst = max(worst, float(np.max(np.abs(tau_py - tau_c))))
        q, dq = rk4_step(model.forward_dynamics, q, dq, tau_py + rng.normal(0, 0.15, 2), dt)
    assert worst <= 1e-10, f"{law}: max |tau_python - tau_c| = {worst:.3e} N m"
    for key in state_py:
        np.testing.assert_allclose(np.asarray(state_c[key]), np.asarray(state_py[key]), rtol=1e-9, atol=1e-9)


def test_control_c_compiles_warning_free(paper, tmp_path):
    import subprocess
    generated = paper[0]
    source = generated.folder / "paper_arm_control.c"
    for define in ([], ["-DPAPER_ARM_USE_FLOAT"]):
        result = subprocess.run(["gcc", *STRICT_FLAGS, *define, "-c", str(source), "-o", str(tmp_path / "c.o")],
                                capture_output=True, text=True)
        assert result.returncode == 0 and not result.stderr, result.stderr


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("law", LAWS)
def test_non_finite_measurement_holds_the_previous_torque(paper, law, bad):
    """Generated Python and C alike: a NaN or infinite input, in any of the 11 (t and each
    element of q, dq, qr, dqr, ddqr: the C tests them all in one sum of x - x), returns the
    previous torque, leaves the state as it was and counts one fault."""
    _, _, control, c = paper
    params = getattr(control, f"{law}_init")()
    q, dq, ref = np.array([0.1, 0.2]), np.zeros(2), np.array([0.3, -0.1])
    good = np.concatenate([[1e-4], q, dq, ref, ref, ref])
    for step in (lambda *a: getattr(control, f"{law}_step")(*a), lambda *a: c.call(f"{law}_step", *a)):
        state = getattr(control, f"{law}_reset")(params, q, dq)
        state, tau = step(params, state, 0.0, q, dq, ref, ref, ref)
        assert np.all(np.isfinite(tau))
        for where in range(good.size):
            bad_inputs = good.copy()
            bad_inputs[where] = bad
            t, arrays = bad_inputs[0], bad_inputs[1:].reshape(5, 2)
            with np.errstate(all="ignore"):
                held, held_tau = step(params, state, t, *arrays)
            np.testing.assert_array_equal(held_tau, tau, err_msg=f"input {where}")
            assert held["faults"] == state["faults"] + 1, where
            for key in state:
                if key != "faults":
                    np.testing.assert_array_equal(np.asarray(held[key]), np.asarray(state[key]), err_msg=key)
