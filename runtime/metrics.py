"""Numbers for one run, per joint.  All of them are computed on the control samples
t_k = k dt, k = 0..N-1, with e = q_r - q (the paper's sign), the true q (not the measured),
and the torque the actuator applied (the controller's torque after the plant's limit,
without the external disturbance).

rmse                 sqrt(mean(e^2)) over the whole run [rad]
rmse_after_1s        the same over t >= 1 s (after the initial transient) [rad]
max_abs_e_after_1s   max |e| over t >= 1 s [rad]
settling_time        first time after which |e| stays below `band` (0.01 rad) to the end of
                     the run [s]; None if the last sample is outside the band
peak_abs_tau         max |tau| [N m]
tau_variation_per_s  sum_k |tau_k - tau_{k-1}| / T, a chattering index [N m/s]
energy               integral of |tau dq| dt, the mechanical work of the actuator [J]
saturated_fraction   share of samples with |tau| at the controller's limit [-]
"""
from __future__ import annotations

import math

import numpy as np

SETTLING_BAND = 0.01    # rad (0.57 deg)
STEADY_AFTER = 1.0      # s


def settling_time(t: np.ndarray, e: np.ndarray, band: float = SETTLING_BAND):
    """First time after which |e| <= band until the end; None if it never gets there."""
    outside = np.flatnonzero(~(np.abs(e) <= band))     # NaN counts as outside
    if outside.size == 0:
        return float(t[0])
    last = outside[-1]
    return None if last == len(t) - 1 else float(t[last + 1])


def _finite_or_none(x: float):
    return float(x) if math.isfinite(x) else None


def joint_metrics(t, e, tau, dq, dt: float, tau_max: float, band: float = SETTLING_BAND,
                  after: float = STEADY_AFTER) -> dict:
    """The metrics of one joint from sampled e, applied tau and dq (1-D arrays, same length)."""
    t, e, tau, dq = (np.asarray(a, dtype=float) for a in (t, e, tau, dq))
    steady = t >= after - 1e-12
    duration = len(t) * dt
    return {
        "rmse": _finite_or_none(np.sqrt(np.mean(e ** 2))),
        "rmse_after_1s": _finite_or_none(np.sqrt(np.mean(e[steady] ** 2))) if steady.any() else None,
        "max_abs_e_after_1s": _finite_or_none(np.max(np.abs(e[steady]))) if steady.any() else None,
        "settling_time": settling_time(t, e, band),
        "peak_abs_tau": _finite_or_none(np.max(np.abs(tau))),
        "tau_variation_per_s": _finite_or_none(np.sum(np.abs(np.diff(tau))) / duration),
        "energy": _finite_or_none(np.sum(np.abs(tau * dq)) * dt),
        "saturated_fraction": _finite_or_none(np.mean(np.abs(tau) >= tau_max * (1 - 1e-9))),
    }


LOST_TRACKING_ERROR = 0.2     # rad: max |e| over the last second of a run
LOST_TRACKING_RMSE = 0.05     # rad: RMSE after the first second (the whole run if shorter)
SATURATED_FRACTION = 0.5      # share of the samples at the controller's torque limit


def run_metrics(t, qr, q, dq, tau_applied, dt: float, tau_max, steps_done: int) -> dict:
    """Per-joint metrics plus the health of the run, one rule for every study:
    nan_torque (the controller gave a non-finite torque), nan_state (a non-finite q or dq),
    blew_up (the state left |x| < 1e6 and the run stopped early), lost_tracking (on some joint
    the max |e| over the last second exceeds 0.2 rad or the RMSE after the first second
    exceeds 0.05 rad, or any of the above), saturated (some joint at its torque limit more than
    half of the time: a bang-bang limit cycle, whatever its error)."""
    e = qr - q
    n = q.shape[1]
    joints = [joint_metrics(t, e[:, i], tau_applied[:, i], dq[:, i], dt, float(tau_max[i])) for i in range(n)]
    nan_torque = not np.all(np.isfinite(tau_applied[:steps_done]))
    nan_state = not (np.all(np.isfinite(q)) and np.all(np.isfinite(dq)))
    blew_up = steps_done < len(t)
    last_second = t >= t[-1] - 1.0
    final_error = np.max(np.abs(e[last_second]))
    steady = [j["rmse_after_1s"] if j["rmse_after_1s"] is not None else j["rmse"] for j in joints]
    drifting = any(x is None or not x <= LOST_TRACKING_RMSE for x in steady)
    lost = nan_torque or nan_state or blew_up or not final_error <= LOST_TRACKING_ERROR or drifting
    saturated = any((j["saturated_fraction"] or 0.0) > SATURATED_FRACTION for j in joints)
    return {"joints": joints, "nan_torque": nan_torque, "nan_state": nan_state, "blew_up": blew_up,
            "lost_tracking": bool(lost), "saturated": bool(saturated)}
