"""Named gain sets of the generated controllers (docs/runtime.md, "Input gains"):

* ``robot``: the generated defaults, X_init() (derived from the robot itself when the
  generated module says so: docs/gains.md);
* ``paper``: the paper's Table 2 values (the generated module's GAIN_SETS["paper"]; a module
  without GAIN_SETS has them as its defaults);
* ``matched``: the paper set with b0 and DeltaM matched to the arm by a rule fixed in advance:

      g_i in [g_min_i, g_max_i]: the range of (M(q)^-1)_ii over the joint-limit box (a grid),
      b0_i = sqrt(g_min_i g_max_i)   (the geometric centre of the range),  delta_m_i = 1 / b0_i.

The rules use the controllers' nominal model (the generated mass_matrix), never a perturbed
plant or any simulation result.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from .models import RobotFiles, python_control, python_model, robot_data

NAMES = ("robot", "paper", "matched")
GRID_EVALUATIONS = 40_000          # grid points over the whole box (about 201 per joint for 2 DOF)
RULE = ("b0_i = sqrt(g_min_i g_max_i), delta_m_i = 1/b0_i, with [g_min_i, g_max_i] the range of "
        "(M(q)^-1)_ii over a grid of the joint-limit box")
INPUT_GAINS = ("b0", "delta_m")    # the fields that carry a law's nominal input gain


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


def named(robot: RobotFiles, law: str, name: str) -> dict:
    """The parameters of one law under a named gain set."""
    control = python_control(robot)
    params = getattr(control, f"{law}_init")()
    if name == "robot":
        return params
    paper = _with(params, getattr(control, "GAIN_SETS", {}).get("paper", {}).get(law, {}))
    if name == "paper":
        return paper
    if name == "matched":
        values = matched(robot)
        return _with(paper, {field: values[field] for field in INPUT_GAINS if field in paper})
    raise ValueError(f"unknown gain set {name!r} ({', '.join(NAMES)})")


def _with(params: dict, values: dict) -> dict:
    out = dict(params)
    for field, value in values.items():
        shape = np.shape(out[field])
        out[field] = np.broadcast_to(np.asarray(value, dtype=float), shape).astype(float).copy() if shape \
            else float(np.asarray(value, dtype=float).reshape(-1)[0])
    return out


def describe(label: str, robot: RobotFiles, params: dict | None = None) -> dict:
    """For metrics.json settings: the set used, the nominal input gains each law got, and the
    range of diag(M^-1) with the matched values beside them (to show where a set's b0 lies)."""
    block = {"set": label, **matched(robot)}
    if params:
        block["used"] = {law: {field: p[field] for field in INPUT_GAINS if field in p} for law, p in params.items()}
    return block
