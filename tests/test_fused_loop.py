"""The python backend's RK4 loop (runtime/loop.py run_fused: one function on scalar locals,
calling the generated *_flat kernels) is the array form of the same loop to the last bit:
the generated array API per step, runtime/integrate.py's rk4_period on PythonPlant, and
the controller state as the generated dicts."""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from talon_robotics.runtime import api, closed_loop_c, integrate, models, studies
from talon_robotics.runtime.loop import fused_loop, run_fused
from talon_robotics.runtime.plan import resolve
from talon_robotics.runtime.plant import PythonPlant
from talon_robotics.runtime.simulate import Settings, execute, prepare
from talon_robotics.runtime.study import load, with_changes

PAPER_ARM = models.embedded("paper_arm")
BACKENDS = ["python"] + (["c"] if closed_loop_c.available() else [])


def array_form(inputs, control, law: str, plant: PythonPlant):
    """The loop as runtime/loop.py wrote it before the fused form: arrays and dicts per step."""
    reset, step = getattr(control, f"{law}_reset"), getattr(control, f"{law}_step")
    q, dq = inputs.q0.tolist(), inputs.dq0.tolist()
    state = reset(inputs.params, inputs.q0 + inputs.noise_q[0], inputs.dq0 + inputs.noise_dq[0])
    qs, taus = [q + dq], []
    for k in range(inputs.steps):
        state, tau = step(inputs.params, state, k * inputs.dt, np.add(q, inputs.noise_q[k]),
                          np.add(dq, inputs.noise_dq[k]), inputs.qr[k], inputs.dqr[k], inputs.ddqr[k])
        taus.append(tau.tolist())
        u = [min(max(t, -limit), limit) + d for t, limit, d in zip(tau.tolist(), inputs.plant_limit.tolist(),
                                                                    inputs.torque[k].tolist())]
        q, dq = integrate.rk4_period(plant.acceleration, q, dq, u, inputs.dt, inputs.substeps)
        qs.append(q + dq)
    return np.array(qs), np.array(taus), state


@pytest.mark.parametrize("law", models.laws(PAPER_ARM))
def test_fused_loop_is_the_array_form_bit_for_bit(law):
    study = with_changes(load(studies.find("case-a")), duration=0.1)
    scenario = resolve(study).scenarios[0]
    inputs, plant_robot = prepare(scenario, law, Settings(dt=1e-3, substeps=2, gains="paper"))
    control = models.python_control(PAPER_ARM)
    plant = PythonPlant(plant_robot, inputs.friction)
    out = run_fused(inputs, control, law, plant)
    states, taus, state = array_form(inputs, control, law, plant)
    assert out.steps_done == inputs.steps
    assert np.array_equal(np.hstack([out.q, out.dq]), states) and np.array_equal(out.tau, taus)
    assert out.final_state.keys() == state.keys()
    for name, value in state.items():
        assert np.array_equal(out.final_state[name], value), name
        assert np.asarray(out.final_state[name]).dtype == np.asarray(value).dtype, name   # ints stay ints


def test_fused_loop_on_three_joints_is_the_array_form_bit_for_bit():
    """The unrolled source for n = 3 (docs/examples/three_link.yaml): every per-joint line
    and the flat trajectory lists (3 + 3 floats a period) are written for n, not for 2."""
    root = Path(__file__).resolve().parents[1]
    study = api.parse_study({"name": "three_link_sine", "robot": str(root / "docs" / "examples" / "three_link.yaml"),
                             "gains": "robot", "duration": 0.05, "dt": 1e-3,
                             "reference": {"type": "sinusoid", "amplitude": 0.3, "frequency": 0.5, "phase": [0.0, 0.5, 1.0]},
                             "disturbances": {"torque_noise_std": 0.1}}, root)
    scenario = resolve(study).scenarios[0]
    robot = scenario.robot
    inputs, plant_robot = prepare(scenario, "computed_torque", Settings(dt=1e-3, substeps=2, gains="robot"))
    control = models.python_control(robot)
    plant = PythonPlant(plant_robot, inputs.friction)
    out = run_fused(inputs, control, "computed_torque", plant)
    states, taus, _ = array_form(inputs, control, "computed_torque", plant)
    assert out.q.shape == (inputs.steps + 1, 3) and out.steps_done == inputs.steps
    assert np.array_equal(np.hstack([out.q, out.dq]), states) and np.array_equal(out.tau, taus)


def test_the_source_is_compiled_once_per_joint_count():
    assert fused_loop(2) is fused_loop(2) and fused_loop(3) is not fused_loop(2)


def test_a_run_that_blows_up_stops_where_the_c_backend_stops():
    """Positive position feedback without torque limits: |q| passes 1e6 within the run."""
    study = with_changes(load(studies.find("case-a")), duration=2.0)
    scenario = resolve(study).scenarios[0]
    settings = Settings(dt=1e-3, substeps=1, gains="paper")
    inputs, plant_robot = prepare(scenario, "pd_gravity", settings)
    inputs.params.update(kp=np.array([-1e4, -1e4]), tau_max=np.array([1e12, 1e12]))
    inputs.plant_limit = np.array([1e12, 1e12])
    runs = [execute(inputs, scenario, "pd_gravity", plant_robot, replace(settings, backend=backend))
            for backend in BACKENDS]
    for out in runs:
        assert 1 < out.steps_done < inputs.steps
        assert np.isnan(out.q[out.steps_done:]).all() and np.isfinite(out.q[:out.steps_done]).all()
        assert np.isfinite(out.tau[:out.steps_done]).all() and np.isnan(out.tau[out.steps_done:]).all()
    assert len({out.steps_done for out in runs}) == 1
