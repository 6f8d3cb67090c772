"""Kinematics: link transforms, end-effector pose (eq. (5), composed with the base pose of
eqs. (2)-(4)) and the geometric Jacobian, from the normalised chain."""
from __future__ import annotations

import sympy as sp

from .chain import Chain, Transform, compose
from .graph import Graph, add, cross, matmul, matvec, sub


def joint_symbols(n: int, name: str) -> list[sp.Symbol]:
    return [sp.Symbol(f"{name}{i}", real=True) for i in range(n)]


def joint_trig(graph: Graph, chain: Chain, q) -> list[tuple[sp.Expr, sp.Expr] | None]:
    """(sin, cos) of each revolute joint's angle q_i + offset_i, bound once so every function
    shares them; None for a prismatic joint (no trigonometry)."""
    out = []
    for joint, qi in zip(chain.joints, q):
        if joint.prismatic:
            out.append(None)
            continue
        theta = qi + joint.offset
        out.append((graph.let(sp.sin(theta)), graph.let(sp.cos(theta))))
    return out


def rotation_z(c, s) -> Transform:
    return Transform([[c, -s, 0], [s, c, 0], [0, 0, 1]], [0, 0, 0])


def translation_z(d) -> Transform:
    return Transform([[1, 0, 0], [0, 1, 0], [0, 0, 1]], [0, 0, d])


def joint_motion(joint, qi, trig) -> Transform:
    """Rz(q_i + offset_i) for a revolute joint, Tz(q_i + offset_i) for a prismatic one."""
    if joint.prismatic:
        return translation_z(qi + joint.offset)
    s, c = trig
    return rotation_z(c, s)


def link_transforms(graph: Graph, chain: Chain, q) -> list[Transform]:
    """^{i-1}T_i = before_i motion_i after_i, multiplied out with the constants folded."""
    transforms = []
    for joint, qi, trig in zip(chain.joints, q, joint_trig(graph, chain, q)):
        T = compose(compose(joint.before, joint_motion(joint, qi, trig)), joint.after)
        transforms.append(Transform(graph.mat(T.R), graph.vec(T.p)))
    return transforms


def world_frames(graph: Graph, chain: Chain, transforms) -> list[Transform]:
    """Link frames 0..n in the world frame (frame 0 is the base)."""
    frames = [Transform([list(r) for r in chain.base.R], list(chain.base.p))]
    for t in transforms:
        prev = frames[-1]
        frames.append(Transform(graph.mat(matmul(prev.R, t.R)),
                                graph.vec(add(prev.p, matvec(prev.R, t.p)))))
    return frames


def end_effector_pose(graph: Graph, chain: Chain, q) -> list:
    last = world_frames(graph, chain, link_transforms(graph, chain, q))[-1]
    return [last.R[i] + [last.p[i]] for i in range(3)] + [[0, 0, 0, 1]]


def jacobian(graph: Graph, chain: Chain, q) -> list:
    """Geometric Jacobian of the end-effector origin, world axes, linear rows first.  Joint i
    turns about (or slides along) z of its joint frame, link frame i-1 . before_i (only its
    z axis and origin are needed); a prismatic column is (z, 0)."""
    frames = world_frames(graph, chain, link_transforms(graph, chain, q))
    tip = frames[-1].p
    columns = []
    for joint, parent in zip(chain.joints, frames[:-1]):
        axis_in_parent = [joint.before.R[r][2] for r in range(3)]
        z = graph.vec(matvec(parent.R, axis_in_parent))
        if joint.prismatic:
            columns.append(z + [0, 0, 0])
            continue
        origin = graph.vec(add(parent.p, matvec(parent.R, joint.before.p)))
        columns.append(graph.vec(cross(z, sub(tip, origin))) + z)
    return [[col[r] for col in columns] for r in range(6)]
