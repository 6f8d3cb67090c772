"""Analytic inverse kinematics of a planar 2R arm (the paper's arm, "derived analytically"
[35]): both elbow solutions as sympy expressions of the target."""
from __future__ import annotations

import sympy as sp

from .chain import Chain


def planar_2r_lengths(chain: Chain):
    """(l1, l2) when the chain is a planar 2R arm: two joints whose constant transforms do not
    rotate (every axis is the base z), with no offsets, each link lying along x of its joint
    frame, and both lengths positive numbers; else None."""
    if chain.dof != 2:
        return None
    first, second = chain.joints
    transforms = (first.before, first.after, second.before, second.after)
    if any(t.R != [[1, 0, 0], [0, 1, 0], [0, 0, 1]] for t in transforms):
        return None
    if any(j.offset != 0 for j in chain.joints) or first.before.p[:2] != [0, 0]:
        return None
    l1_vector = [a + b for a, b in zip(first.after.p, second.before.p)]
    l1, l2 = l1_vector[0], second.after.p[0]
    if l1_vector[1] != 0 or second.after.p[1] != 0:
        return None
    if not all(isinstance(x, sp.Expr) and x.is_number and x > 0 for x in (sp.sympify(l1), sp.sympify(l2))):
        return None
    return sp.sympify(l1), sp.sympify(l2)


def is_planar_2r(chain: Chain) -> bool:
    return planar_2r_lengths(chain) is not None


def planar_2r_inverse_kinematics(chain: Chain, x, y):
    """Both analytic solutions for a tip at (x, y) in the base plane: returns (elbow_up,
    elbow_down) as sympy pairs, and the reachability measure 1 - D^2 (>= 0 iff the target is
    reachable), where D = cos q2 = (x^2 + y^2 - l1^2 - l2^2) / (2 l1 l2).
    "Elbow up" is q2 > 0 (counter-clockwise elbow), the solution Case B uses."""
    lengths = planar_2r_lengths(chain)
    if lengths is None:
        raise ValueError(f"{chain.name}: analytic IK needs a planar 2R arm (parallel joint axes, "
                         "no offsets, links along x)")
    l1, l2 = lengths
    D = (x**2 + y**2 - l1**2 - l2**2) / (2 * l1 * l2)
    solutions = []
    for sign in (1, -1):
        q2 = sign * sp.acos(sp.Min(sp.Max(D, -1), 1))   # clipped: defined even out of reach
        q1 = sp.atan2(y, x) - sp.atan2(l2 * sp.sin(q2), l1 + l2 * sp.cos(q2))
        solutions.append((q1, q2))
    return solutions[0], solutions[1], 1 - D**2
