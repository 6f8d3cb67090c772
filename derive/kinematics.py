"""Kinematics: DH link transforms, end-effector pose (eq. (5), composed with the base pose of
eqs. (2)-(4)), geometric Jacobian, and the analytic inverse kinematics of a planar 2R arm."""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .symbolic import Chain, Graph, add, cross, matmul, matvec, sin_cos, sub


@dataclass(frozen=True)
class LinkTransform:
    """^{i-1}T_i = (R, p): frame i's orientation and origin in frame i-1."""
    R: list
    p: list


def joint_symbols(n: int, name: str) -> list[sp.Symbol]:
    return [sp.Symbol(f"{name}{i}", real=True) for i in range(n)]


def joint_trig(graph: Graph, chain: Chain, q) -> list[tuple[sp.Expr, sp.Expr]]:
    """(sin, cos) of each joint angle q_i + offset_i, bound once so every function shares them."""
    out = []
    for link, qi in zip(chain.links, q):
        theta = qi + link.offset
        out.append((graph.let(sp.sin(theta)), graph.let(sp.cos(theta))))
    return out


def link_transforms(graph: Graph, chain: Chain, q) -> list[LinkTransform]:
    transforms = []
    for link, (s, c) in zip(chain.links, joint_trig(graph, chain, q)):
        sa, ca = sin_cos(link.alpha)
        a, d = link.a, link.d
        if chain.dh == "standard":    # Rz(theta) Tz(d) Tx(a) Rx(alpha)
            R = [[c, -s * ca, s * sa], [s, c * ca, -c * sa], [0, sa, ca]]
            p = [a * c, a * s, d]
        else:                         # modified: Rx(alpha) Tx(a) Rz(theta) Tz(d)
            R = [[c, -s, 0], [s * ca, c * ca, -sa], [s * sa, c * sa, ca]]
            p = [a, -sa * d, ca * d]
        transforms.append(LinkTransform(graph.mat(R), graph.vec(p)))
    return transforms


def world_frames(graph: Graph, chain: Chain, transforms) -> list[LinkTransform]:
    """Frames 0..n in the world frame (frame 0 is the base)."""
    frames = [LinkTransform([list(r) for r in chain.base_rotation], list(chain.base_position))]
    for t in transforms:
        prev = frames[-1]
        frames.append(LinkTransform(graph.mat(matmul(prev.R, t.R)),
                                    graph.vec(add(prev.p, matvec(prev.R, t.p)))))
    return frames


def end_effector_pose(graph: Graph, chain: Chain, q) -> list:
    last = world_frames(graph, chain, link_transforms(graph, chain, q))[-1]
    return [last.R[i] + [last.p[i]] for i in range(3)] + [[0, 0, 0, 1]]


def jacobian(graph: Graph, chain: Chain, q) -> list:
    """Geometric Jacobian of the end-effector origin, world axes, linear rows first."""
    frames = world_frames(graph, chain, link_transforms(graph, chain, q))
    tip = frames[-1].p
    # Joint i turns about z of frame i-1 (standard DH) or of frame i (modified DH).
    axis_frames = frames[:-1] if chain.dh == "standard" else frames[1:]
    columns = []
    for f in axis_frames:
        z = [f.R[0][2], f.R[1][2], f.R[2][2]]
        columns.append(graph.vec(cross(z, sub(tip, f.p))) + z)
    return [[col[r] for col in columns] for r in range(6)]


class UnreachableTarget(ValueError):
    pass


def is_planar_2r(chain: Chain) -> bool:
    return (chain.dof == 2 and chain.dh == "standard"
            and all(link.alpha == 0 and link.offset == 0 for link in chain.links)
            and chain.links[1].d == 0)


def planar_2r_inverse_kinematics(chain: Chain, x, y):
    """Both analytic solutions of a planar 2R arm (standard DH, zero twists) for a tip at
    (x, y) in the base plane: returns (elbow_up, elbow_down) as sympy pairs, and the
    reachability measure 1 - D^2 (>= 0 iff the target is reachable), where
    D = cos q2 = (x^2 + y^2 - l1^2 - l2^2) / (2 l1 l2).
    "Elbow up" is q2 > 0 (counter-clockwise elbow), the solution Case B uses."""
    if not is_planar_2r(chain):
        raise ValueError(f"{chain.name}: analytic IK needs a planar 2R arm (standard DH, zero twists and offsets)")
    l1, l2 = chain.links[0].a, chain.links[1].a
    D = (x**2 + y**2 - l1**2 - l2**2) / (2 * l1 * l2)
    solutions = []
    for sign in (1, -1):
        q2 = sign * sp.acos(sp.Min(sp.Max(D, -1), 1))   # clipped: defined even out of reach
        q1 = sp.atan2(y, x) - sp.atan2(l2 * sp.sin(q2), l1 + l2 * sp.cos(q2))
        solutions.append((q1, q2))
    return solutions[0], solutions[1], 1 - D**2


def solve_planar_2r(chain: Chain, x: float, y: float, elbow: str = "up") -> tuple[float, float]:
    """Numeric IK; raises UnreachableTarget with the distance and the reach when out of reach."""
    up, down, reach = planar_2r_inverse_kinematics(chain, sp.Float(x), sp.Float(y))
    if float(reach) < 0:
        l1, l2 = float(chain.links[0].a), float(chain.links[1].a)
        raise UnreachableTarget(f"target ({x}, {y}) at {float(sp.sqrt(x*x + y*y)):.4g} m is outside "
                                f"the annulus [{abs(l1 - l2):.4g}, {l1 + l2:.4g}] m")
    q1, q2 = up if elbow == "up" else down
    return float(q1), float(q2)
