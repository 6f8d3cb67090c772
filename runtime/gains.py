"""The controllers' nominal input gain: the paper's b0 = 60 (DeltaM = 1/60), or "matched" to
the arm by a rule fixed in advance (docs/runtime.md, "Input gains"):

    g_i in [g_min_i, g_max_i]: the range of (M(q)^-1)_ii over the joint-limit box (a grid),
    b0_i = sqrt(g_min_i g_max_i)   (the geometric centre of the range),  delta_m_i = 1 / b0_i.

Only b0 (FNTSMC-LESO, LADRC) and delta_m (BFASMC-NN) change; every other gain keeps its
generated default.  The rule uses the controllers' nominal model (the generated mass_matrix),
never a perturbed plant or any simulation result.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from .models import RobotFiles, python_model, robot_data

GAIN_SETS = ("paper", "matched")
GRID_EVALUATIONS = 40_000          # grid points over the whole box (about 201 per joint for 2 DOF)
RULE = ("b0_i = sqrt(g_min_i g_max_i), delta_m_i = 1/b0_i, with [g_min_i, g_max_i] the range of "
        "(M(q)^-1)_ii over a grid of the joint-limit box")


def grid_points(dof: int) -> int:
    """Points per joint: odd (so a symmetric range contains its centre), about
    GRID_EVALUATIONS in total, at least 3."""
    k = max(3, int(round(GRID_EVALUATIONS ** (1.0 / dof))))
    return k if k % 2 else k + 1


@lru_cache(maxsize=None)
def input_gain_range(robot: RobotFiles) -> tuple[np.ndarray, np.ndarray, int]:
    """(g_min, g_max, points per joint): the range of diag(M(q)^-1) over the grid of the robot
    file's joint limits (a joint without limits spans [-pi, pi])."""
    data = robot_data(robot.robot_file)
    lower = np.where(np.isfinite(data.q_min), data.q_min, -np.pi)
    upper = np.where(np.isfinite(data.q_max), data.q_max, np.pi)
    k = grid_points(data.dof)
    axes = [np.linspace(lo, hi, k) for lo, hi in zip(lower, upper)]
    q = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, data.dof)
    g = np.diagonal(np.linalg.inv(python_model(robot).mass_matrix(q)), axis1=-2, axis2=-1)
    return g.min(axis=0), g.max(axis=0), k


def matched(robot: RobotFiles) -> dict:
    """The matched input gains of a robot and where they come from."""
    g_min, g_max, k = input_gain_range(robot)
    b0 = np.sqrt(g_min * g_max)
    return {"b0": b0, "delta_m": 1.0 / b0, "diag_Minv_min": g_min, "diag_Minv_max": g_max,
            "grid_points_per_joint": k, "rule": RULE}


def apply(params: dict, gain_set: str, robot: RobotFiles) -> dict:
    """params with the gain set's b0 / delta_m (only the fields the law has)."""
    if gain_set == "paper":
        return params
    if gain_set != "matched":
        raise ValueError(f"unknown gain set {gain_set!r} ({' or '.join(GAIN_SETS)})")
    values = matched(robot)
    out = dict(params)
    for name in ("b0", "delta_m"):
        if name in out:
            out[name] = np.broadcast_to(values[name], np.shape(out[name])).astype(float).copy()
    return out


def describe(gain_set: str, robot: RobotFiles) -> dict:
    """For metrics.json settings: the set used, the range of diag(M^-1) and the matched values
    (recorded for the paper set too, to show where 60 lies)."""
    values = matched(robot)
    block = {"set": gain_set, **values}
    if gain_set == "paper":
        block["note"] = "paper gains used: b0 = 60, delta_m = 1/60 (the matched values are for comparison)"
    return block
