"""The planar 2R arm's analytic inverse kinematics (derive.mechanics.planar_ik) evaluated at a
numeric target, for tests: the angles of one elbow, or UnreachableTarget with the reach."""
from __future__ import annotations

import sympy as sp
from talon_robotics.derive.mechanics.planar_ik import (
    planar_2r_inverse_kinematics,
    planar_2r_lengths,
)


class UnreachableTarget(ValueError):
    pass


def solve_planar_2r(chain, x: float, y: float, elbow: str = "up") -> tuple[float, float]:
    up, down, reach = planar_2r_inverse_kinematics(chain, sp.Float(x), sp.Float(y))
    if float(reach) < 0:
        l1, l2 = (float(v) for v in planar_2r_lengths(chain))
        raise UnreachableTarget(f"target ({x}, {y}) at {float(sp.sqrt(x*x + y*y)):.4g} m is outside "
                                f"the annulus [{abs(l1 - l2):.4g}, {l1 + l2:.4g}] m")
    q1, q2 = up if elbow == "up" else down
    return float(q1), float(q2)
