"""One closed-loop run, in plain Python on the generated Python code (the "python" backend).

Within control period k (t_k = k dt), in this order, in both backends:
  1. measure: y = (q + noise_q[k], dq + noise_dq[k])  (a NaN noise row is a dropout);
  2. the controller step gives tau_k (already saturated to its own tau_max; a NaN
     measurement holds the previous torque);
  3. the plant clips tau_k to its actuator limit and adds the external torque[k];
  4. `substeps` RK4 steps carry (q, dq) to t_{k+1} with that torque held (ZOH).
A run stops early (the rest is NaN) if |q| or |dq| exceeds 1e6 or is not finite.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .integrate import SCIPY_DEFAULTS, adaptive_period, rk4_period
from .plant import StickSlip

BLOW_UP = 1e6


@dataclass
class LoopInputs:
    dt: float
    substeps: int
    q0: np.ndarray
    dq0: np.ndarray
    qr: np.ndarray            # (N, n) reference, sampled at t_k
    dqr: np.ndarray
    ddqr: np.ndarray
    torque: np.ndarray        # (N, n) external torque [N m]
    noise_q: np.ndarray       # (N, n)
    noise_dq: np.ndarray      # (N, n)
    plant_limit: np.ndarray   # (n,) actuator limit of the plant [N m]
    friction: StickSlip
    params: dict              # controller parameters (X_init() with overrides)

    @property
    def steps(self) -> int:
        return len(self.qr)

    @property
    def t(self) -> np.ndarray:
        return np.arange(self.steps) * self.dt


@dataclass
class LoopOutputs:
    q: np.ndarray             # (N+1, n) true joint angles at t_0 .. t_N
    dq: np.ndarray            # (N+1, n)
    tau: np.ndarray           # (N, n) controller torque (before the plant's clip)
    final_state: dict         # controller state after the last step
    steps_done: int           # N unless the run blew up
    seconds: float            # wall time of the loop


def law_functions(control_module, law: str):
    return tuple(getattr(control_module, f"{law}_{part}") for part in ("init", "reset", "step"))


def run_python(inputs: LoopInputs, control_module, law: str, plant, integrator: str = "rk4",
               progress=None) -> LoopOutputs:
    """The closed loop in Python.  integrator: "rk4" (the runtime's), "adaptive" (solve_ivp
    once per control period, DOP853 with tight tolerances: the reference), or "solve_ivp"
    (the same with scipy's default RK45 tolerances: the benchmark's baseline)."""
    if integrator not in ("rk4", "adaptive", "solve_ivp"):
        raise ValueError(f"unknown integrator {integrator!r}")
    adaptive_options = SCIPY_DEFAULTS if integrator == "solve_ivp" else {}
    _, reset, step = law_functions(control_module, law)
    n, steps, dt, substeps = len(inputs.q0), inputs.steps, inputs.dt, inputs.substeps
    params = inputs.params
    accel = plant.acceleration
    limits = [float(x) for x in inputs.plant_limit]
    torque, noise_q, noise_dq = inputs.torque.tolist(), inputs.noise_q.tolist(), inputs.noise_dq.tolist()
    qr, dqr, ddqr = list(inputs.qr), list(inputs.dqr), list(inputs.ddqr)
    q, dq = [float(x) for x in inputs.q0], [float(x) for x in inputs.dq0]
    q_out = np.full((steps + 1, n), np.nan)
    dq_out = np.full((steps + 1, n), np.nan)
    tau_out = np.full((steps, n), np.nan)
    q_out[0], dq_out[0] = q, dq
    qm, dqm = np.empty(n), np.empty(n)
    state = reset(params, np.add(q, noise_q[0]), np.add(dq, noise_dq[0]))
    report_every = max(1, steps // 20)
    started = time.perf_counter()
    done = steps
    for k in range(steps):
        nq, ndq = noise_q[k], noise_dq[k]
        for i in range(n):
            qm[i] = q[i] + nq[i]
            dqm[i] = dq[i] + ndq[i]
        state, tau = step(params, state, k * dt, qm, dqm, qr[k], dqr[k], ddqr[k])
        tau = tau.tolist()
        tau_out[k] = tau
        d = torque[k]
        u = [min(max(tau[i], -limits[i]), limits[i]) + d[i] for i in range(n)]
        if integrator == "rk4":
            q, dq = rk4_period(accel, q, dq, u, dt, substeps)
        else:
            q, dq = adaptive_period(accel, q, dq, u, dt, **adaptive_options)
        if not all(abs(x) < BLOW_UP for x in q + dq):
            done = k + 1
            break
        q_out[k + 1], dq_out[k + 1] = q, dq
        if progress and (k + 1) % report_every == 0:
            progress((k + 1) / steps)
    return LoopOutputs(q_out, dq_out, tau_out, state, done, time.perf_counter() - started)
