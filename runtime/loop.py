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

import math
import time
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .integrate import SCIPY_DEFAULTS, adaptive_period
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
    command: np.ndarray | None = None    # (N, n) the controller's own torque (C backend, embedded runs)
    measured: np.ndarray | None = None   # (N, 2n) the q and dq the controller was given (likewise)
    cpu_seconds: float = math.nan        # CPU time of the loop's thread (descheduled time not counted)


def law_functions(control_module, law: str):
    return tuple(getattr(control_module, f"{law}_{part}") for part in ("init", "reset", "step"))


def run_python(inputs: LoopInputs, control_module, law: str, plant, integrator: str = "rk4",
               progress=None) -> LoopOutputs:
    """The closed loop in Python.  integrator: "rk4" (the runtime's), "adaptive" (solve_ivp
    once per control period, DOP853 with tight tolerances: the reference), or "solve_ivp"
    (the same with scipy's default RK45 tolerances: the benchmark's baseline)."""
    if integrator == "rk4":
        return run_fused(inputs, control_module, law, plant, progress)
    if integrator not in ("adaptive", "solve_ivp"):
        raise ValueError(f"unknown integrator {integrator!r}")
    adaptive_options = SCIPY_DEFAULTS if integrator == "solve_ivp" else {}
    _, reset, step = law_functions(control_module, law)
    n, steps, dt = len(inputs.q0), inputs.steps, inputs.dt
    params = inputs.params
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
        q, dq = adaptive_period(plant.acceleration, q, dq, u, dt, **adaptive_options)
        if not all(abs(x) < BLOW_UP for x in q + dq):
            done = k + 1
            break
        q_out[k + 1], dq_out[k + 1] = q, dq
        if progress and (k + 1) % report_every == 0:
            progress((k + 1) / steps)
    return LoopOutputs(q_out, dq_out, tau_out, state, done, time.perf_counter() - started)


def run_fused(inputs: LoopInputs, control_module, law: str, plant, progress=None) -> LoopOutputs:
    """The RK4 loop of run_python as one function on plain floats (fused_loop), calling the
    generated kernels X_step_flat and forward_dynamics_flat: no array and no dict per step.
    It does the operations of the array form (runtime/integrate.py, plant.PythonPlant) in
    the same order, so the results are the same to the last bit."""
    n, steps = len(inputs.q0), inputs.steps
    init, reset, step = (getattr(control_module, f"{law}_{part}") for part in ("init", "reset_flat", "step_flat"))
    params = tuple(float(x) for name in init() for x in np.ravel(inputs.params[name]))
    noise_q, noise_dq = inputs.noise_q.tolist(), inputs.noise_dq.tolist()
    q0, dq0 = inputs.q0.tolist(), inputs.dq0.tolist()
    state0 = reset(params, *np.add(q0, noise_q[0]).tolist(), *np.add(dq0, noise_dq[0]).tolist())
    report_every = max(1, steps // 20)
    started, started_cpu = time.perf_counter(), time.thread_time()
    states, taus, state, done = fused_loop(n)(
        step, plant.forward_dynamics_flat, plant.friction_rows, params, state0,
        *q0, *dq0, inputs.dt, inputs.substeps, steps, inputs.plant_limit.tolist(), inputs.torque.tolist(),
        noise_q, noise_dq, inputs.qr.tolist(), inputs.dqr.tolist(), inputs.ddqr.tolist(), progress, report_every)
    seconds, cpu_seconds = time.perf_counter() - started, time.thread_time() - started_cpu
    q_out, dq_out = np.full((steps + 1, n), np.nan), np.full((steps + 1, n), np.nan)
    tau_out = np.full((steps, n), np.nan)
    states, taus = np.array(states).reshape(-1, 2 * n), np.array(taus).reshape(-1, n)
    q_out[:len(states)], dq_out[:len(states)] = states[:, :n], states[:, n:]
    tau_out[:len(taus)] = taus
    final = getattr(control_module, f"{law}_reset")(inputs.params, inputs.q0, inputs.dq0)
    return LoopOutputs(q_out, dq_out, tau_out, record(state, final), done, seconds, cpu_seconds=cpu_seconds)


def record(flat: tuple, template: dict) -> dict:
    """A flat state tuple as the dict of the generated API (template: one such dict, for
    the field names and shapes); ints stay ints."""
    out, at = {}, 0
    for name, value in template.items():
        shape = np.shape(value)
        size = int(np.prod(shape)) if shape else 1
        out[name] = np.array(flat[at:at + size]).reshape(shape) if shape else flat[at]
        at += size
    return out


@lru_cache(maxsize=None)
def fused_loop(n: int):
    """The whole RK4 loop for n joints with every vector unrolled into scalar locals: its
    source is written out by _fused_source and compiled once per n (plain Python has no
    faster form than straight-line float arithmetic on locals).  It keeps the trajectory
    and the torques as flat lists of floats, which the cyclic garbage collector does not
    track: a tuple per period kept would be, and its full collections (each a pass over
    every object of the process, about 15 ms with the runtime loaded) took 10-20 % of a
    Case A run at one RK4 step per period.  Returns (states, taus, state, steps done):
    states holds q and dq at the start and after each period done, n + n floats each,
    taus n floats a period."""
    namespace = {"exp": math.exp, "tanh": math.tanh, "BLOW_UP": BLOW_UP}
    exec(compile(_fused_source(n), f"<fused_loop({n})>", "exec"), namespace)
    return namespace["fused_loop"]


def _fused_source(n: int) -> str:
    J = range(n)

    def names(prefix: str) -> str:
        return ", ".join(f"{prefix}{i}" for i in J)

    def acceleration(out: str, q: str, v: str) -> str:
        """ddq = forward_dynamics(q, v, u + friction swap(v)): plant.PythonPlant.acceleration."""
        # fc sign(v) as (fc, -fc, 0.0) and fs - fc as peak: the same values (fc >= 0), fewer operations
        swap = [f"u{i} + ((fc{i} if {v}{i} > 0.0 else (nfc{i} if {v}{i} < 0.0 else 0.0)) - (fc{i} + "
                f"peak{i} * exp(-(x{i} * x{i}))) * tanh({v}{i} / eps{i}))" for i in J]
        return "\n".join([f"            {names('x')}, = {', '.join(f'{v}{i} / vs{i}' for i in J)}",
                          f"            {names(out)}, = fd({names(q)}, {names(v)}, {', '.join(swap)})"])

    def assign(out: str, expr) -> str:
        return f"            {names(out)}, = {', '.join(expr(i) for i in J)}"

    lines = [
        f"def fused_loop(step, fd, friction, params, state, {names('q')}, {names('v')}, dt, substeps, steps,",
        "               limits, torque, noise_q, noise_dq, qr, dqr, ddqr, progress, report_every):",
        f"    {', '.join(f'(fc{i}, fs{i}, vs{i}, eps{i})' for i in J)}, = friction",
        f"    {names('nfc')}, = {', '.join(f'-fc{i}' for i in J)}",
        f"    {names('peak')}, = {', '.join(f'fs{i} - fc{i}' for i in J)}",
        f"    {names('lim')}, = limits",
        "    h = dt / substeps",
        "    half, sixth = 0.5 * h, h / 6.0",
        f"    states, taus = [{names('q')}, {names('v')}], []",
        "    keep_state, keep_tau = states.extend, taus.extend",
        # the period's inputs unpacked by the for statement itself: no index, no star-call
        (f"    for k, ({names('nq')},), ({names('nv')},), ({names('r')},), ({names('dr')},), ({names('ddr')},), "
         f"({names('d')},) in zip(range(steps), noise_q, noise_dq, qr, dqr, ddqr, torque):"),
        (f"        state, tau = step(params, state, k * dt, {', '.join(f'q{i} + nq{i}' for i in J)}, "
         f"{', '.join(f'v{i} + nv{i}' for i in J)}, {names('r')}, {names('dr')}, {names('ddr')})"),
        "        keep_tau(tau)",
        f"        {names('tau')}, = tau",
        f"        {', '.join(f'u{i}' for i in J)}, = {', '.join(f'min(max(tau{i}, -lim{i}), lim{i}) + d{i}' for i in J)}",
        "        for _ in range(substeps):",
        acceleration("a1_", "q", "v"),
        assign("q2_", lambda i: f"q{i} + half * v{i}"), assign("v2_", lambda i: f"v{i} + half * a1_{i}"),
        acceleration("a2_", "q2_", "v2_"),
        assign("q3_", lambda i: f"q{i} + half * v2_{i}"), assign("v3_", lambda i: f"v{i} + half * a2_{i}"),
        acceleration("a3_", "q3_", "v3_"),
        assign("q4_", lambda i: f"q{i} + h * v3_{i}"), assign("v4_", lambda i: f"v{i} + h * a3_{i}"),
        acceleration("a4_", "q4_", "v4_"),
        assign("q", lambda i: f"q{i} + sixth * (v{i} + 2.0 * v2_{i} + 2.0 * v3_{i} + v4_{i})"),
        assign("v", lambda i: f"v{i} + sixth * (a1_{i} + 2.0 * a2_{i} + 2.0 * a3_{i} + a4_{i})"),
        f"        if not ({' and '.join(f'abs({x}{i}) < BLOW_UP' for x in 'qv' for i in J)}):",
        "            return states, taus, state, k + 1",
        f"        keep_state(({names('q')}, {names('v')}))",
        "        if progress and (k + 1) % report_every == 0:",
        "            progress((k + 1) / steps)",
        "    return states, taus, state, steps",
    ]
    return "\n".join(lines) + "\n"
