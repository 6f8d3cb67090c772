"""Plant integration over one control period with the torque held (zero-order hold).

* rk4_period: fixed-step RK4 with `substeps` steps of dt/substeps, the integrator of both
  backends (runtime/c/closed_loop.c repeats it operation for operation).
* adaptive_period: scipy's solve_ivp (DOP853, tight tolerances) between two control samples
  with the same held torque: the reference that shows the fixed-step error is negligible.

`acceleration(q, dq, u) -> ddq` works on lists of floats (see plant.PythonPlant).
"""
from __future__ import annotations

from scipy.integrate import solve_ivp

REFERENCE_RTOL = 1e-11
REFERENCE_ATOL = 1e-13
SCIPY_DEFAULTS = {"method": "RK45", "rtol": 1e-3, "atol": 1e-6}


def rk4_period(acceleration, q: list, dq: list, u: list, dt: float, substeps: int):
    """State after one control period: `substeps` classic RK4 steps of h = dt/substeps."""
    h = dt / substeps
    half, sixth = 0.5 * h, h / 6.0
    for _ in range(substeps):
        a1 = acceleration(q, dq, u)
        q2 = [x + half * v for x, v in zip(q, dq)]
        v2 = [v + half * a for v, a in zip(dq, a1)]
        a2 = acceleration(q2, v2, u)
        q3 = [x + half * v for x, v in zip(q, v2)]
        v3 = [v + half * a for v, a in zip(dq, a2)]
        a3 = acceleration(q3, v3, u)
        q4 = [x + h * v for x, v in zip(q, v3)]
        v4 = [v + h * a for v, a in zip(dq, a3)]
        a4 = acceleration(q4, v4, u)
        q = [x + sixth * (k1 + 2.0 * k2 + 2.0 * k3 + k4) for x, k1, k2, k3, k4 in zip(q, dq, v2, v3, v4)]
        dq = [v + sixth * (k1 + 2.0 * k2 + 2.0 * k3 + k4) for v, k1, k2, k3, k4 in zip(dq, a1, a2, a3, a4)]
    return q, dq


def adaptive_period(acceleration, q: list, dq: list, u: list, dt: float,
                    rtol: float = REFERENCE_RTOL, atol: float = REFERENCE_ATOL, method: str = "DOP853"):
    """State after one control period by an adaptive solver (same held u).  The defaults
    are the reference (DOP853, tight tolerances); the benchmark's "solve_ivp per period" loop
    uses scipy's defaults (RK45, rtol 1e-3, atol 1e-6)."""
    n = len(q)

    def rhs(_t, x):
        return list(x[n:]) + acceleration(x[:n].tolist(), x[n:].tolist(), u)
    sol = solve_ivp(rhs, (0.0, dt), list(q) + list(dq), method=method, rtol=rtol, atol=atol)
    if not sol.success:
        raise RuntimeError(f"reference integrator failed: {sol.message}")
    x = sol.y[:, -1]
    return x[:n].tolist(), x[n:].tolist()
