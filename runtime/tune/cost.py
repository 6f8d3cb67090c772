"""The one cost every law is tuned on (docs/tuning.md, "Cost"), from the runtime's metrics.

Per seed s:   c_s = max_i rmse_after_1s_i                         (rad)
                  + w     * mean_i tau_variation_per_s_i / tau_max_i  (chattering, 1/s)
                  + w_sat * max_i saturated_fraction_i              (time at the torque limit)
              c_s = FAILURE_COST if the run failed (NaN torque or state, blow-up, lost tracking,
                    or any non-finite metric).
The cost is the mean of c_s over the seeds.  A failure is a large finite number, never a crash."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

FAILURE_COST = 100.0            # rad-equivalent: far above any healthy run's cost
FAILURE_FLAGS = ("nan_torque", "nan_state", "blew_up", "lost_tracking")


@dataclass(frozen=True)
class CostWeights:
    chattering: float = 1.0e-5   # rad per (1/s): 100 /s of normalised torque variation = 1 mrad
    saturation: float = 1.0e-2   # rad per unit fraction: 10 % of the time at the limit = 1 mrad


@dataclass(frozen=True)
class Terms:
    """One run's parts of the cost (NaN where the run gave no number)."""
    tracking: float
    chattering: float
    saturation: float
    failed: bool

    def cost(self, weights: CostWeights) -> float:
        if self.failed:
            return FAILURE_COST
        return self.tracking + weights.chattering * self.chattering + weights.saturation * self.saturation


def terms(metrics: dict, tau_max) -> Terms:
    """The cost terms of one run's metrics (runtime metrics: joints[i] and the health flags)."""
    joints = metrics.get("joints") or []
    limit = np.broadcast_to(np.asarray(tau_max, dtype=float), (len(joints),))
    try:
        tracking = max(float(j["rmse_after_1s"]) for j in joints)
        chattering = float(np.mean([float(j["tau_variation_per_s"]) / lim for j, lim in zip(joints, limit)]))
        saturation = max(float(j["saturated_fraction"]) for j in joints)
    except (KeyError, TypeError, ValueError):
        return Terms(math.nan, math.nan, math.nan, True)
    failed = any(bool(metrics.get(flag)) for flag in FAILURE_FLAGS) or not all(
        math.isfinite(x) for x in (tracking, chattering, saturation))
    return Terms(tracking, chattering, saturation, failed)


def mean_cost(runs: list, weights: CostWeights) -> float:
    """The mean over seeds (or scenarios) of each run's cost."""
    return float(np.mean([t.cost(weights) for t in runs]))


def summary(runs: list, weights: CostWeights) -> dict:
    """cost, and the mean tracking and chattering terms of the healthy runs (for the fronts)."""
    healthy = [t for t in runs if not t.failed]
    mean = (lambda xs: float(np.mean(xs))) if healthy else (lambda xs: math.nan)
    return {"cost": mean_cost(runs, weights), "failed": len(runs) - len(healthy),
            "tracking": mean([t.tracking for t in healthy]), "chattering": mean([t.chattering for t in healthy]),
            "saturation": mean([t.saturation for t in healthy])}
