"""The robot as the mechanics stage sees it: a serial chain of joints, each a constant
transform from its parent link, a motion about its own z axis, and a constant transform to
its link, with the link's inertial parameters as sympy values.

Every input convention maps into this once (:mod:`derive.mechanics.dh` for DH tables), so
kinematics and dynamics never branch on where a robot came from:

    link frame i = link frame i-1 . before_i . Rz(q_i + offset_i) . after_i

The joint frame J_i = link frame i-1 . before_i . Rz(q_i + offset_i) is where joint i turns
about z; the dynamics run in joint frames, the kinematics in link frames.  Constants stay
exact sympy numbers (or symbols, when a caller derives with symbolic parameters), so zeros
and ones fold away.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .graph import add, dot, matadd, matmul, matvec, number, sin_cos

I3 = ((1, 0, 0), (0, 1, 0), (0, 0, 1))


@dataclass(frozen=True)
class Transform:
    """A rigid transform (R, p): a child frame's orientation and origin in its parent."""
    R: list
    p: list

    @property
    def is_identity(self) -> bool:
        return (all(self.R[i][j] == (1 if i == j else 0) for i in range(3) for j in range(3))
                and all(x == 0 for x in self.p))


IDENTITY = Transform([list(r) for r in I3], [0, 0, 0])


def compose(a: Transform, b: Transform) -> Transform:
    """a . b (b expressed in a's child frame); identities are skipped so that a composed
    constant is exactly the other factor."""
    if a.is_identity:
        return b
    if b.is_identity:
        return a
    return Transform(matmul(a.R, b.R), add(a.p, matvec(a.R, b.p)))


@dataclass(frozen=True)
class Body:
    """Inertial parameters about the link frame's origin, in link-frame axes (linear in the
    standard parameters, as the identification regressor will need)."""
    mass: sp.Expr
    first_moment: tuple      # h = m c
    inertia: tuple           # 3x3 about the frame origin: I_c + m (c.c 1 - c c^T)


@dataclass(frozen=True)
class Joint:
    """One revolute joint and the link it moves."""
    before: Transform        # link frame i-1 -> joint frame J_i (at q = -offset)
    after: Transform         # joint frame J_i, after the rotation -> link frame i
    offset: sp.Expr          # added to q_i in the joint angle
    body: Body               # the link, in link frame i
    viscous: sp.Expr
    coulomb: sp.Expr


@dataclass(frozen=True)
class Chain:
    """A serial chain on a fixed base: link frame 0 is the base frame, placed in the world by
    ``base``; gravity is given in the base frame, the pose and Jacobian in the world."""
    name: str
    gravity: tuple
    joints: tuple
    base: Transform

    @property
    def dof(self) -> int:
        return len(self.joints)


def body_from_com(mass, com, inertia_about_com) -> Body:
    m, c = mass, list(com)
    cc = dot(c, c)
    inertia = [[inertia_about_com[i][j] + m * ((cc if i == j else 0) - c[i] * c[j])
                for j in range(3)] for i in range(3)]
    return Body(m, tuple(m * x for x in c), tuple(tuple(r) for r in inertia))


def add_point_mass(body: Body, mass, position) -> Body:
    point = body_from_com(mass, position, [[0] * 3 for _ in range(3)])
    return Body(body.mass + point.mass,
                tuple(add(body.first_moment, point.first_moment)),
                tuple(tuple(r) for r in matadd(body.inertia, point.inertia)))


def rpy_matrix(rpy) -> list:
    """R = Rz(psi) Ry(theta) Rx(phi), eq. (4)."""
    (sr, cr), (sp_, cp), (sy, cy) = (sin_cos(x) for x in rpy)
    return [[cy * cp, cy * sp_ * sr - sy * cr, cy * sp_ * cr + sy * sr],
            [sy * cp, sy * sp_ * sr + cy * cr, sy * sp_ * cr - cy * sr],
            [-sp_, cp * sr, cp * cr]]


def chain_from_robot(robot) -> Chain:
    """A validated robot file (:class:`derive.input.robot.Robot`) as a chain of sympy
    numbers; the payload rides on the last link."""
    from .dh import dh_joint
    joints = []
    for i, j in enumerate(robot.joints):
        body = body_from_com(number(j.mass), [number(x) for x in j.com],
                             [[number(x) for x in row] for row in j.inertia])
        if i == robot.dof - 1 and robot.payload.mass > 0:
            body = add_point_mass(body, number(robot.payload.mass),
                                  [number(x) for x in robot.payload.com])
        joints.append(dh_joint(robot.dh, number(j.a), number(j.alpha), number(j.d), number(j.offset),
                               body, number(j.friction.viscous), number(j.friction.coulomb)))
    base = Transform([list(r) for r in rpy_matrix(robot.base.rpy)], [number(x) for x in robot.base.position])
    return Chain(robot.name, tuple(number(g) for g in robot.gravity), tuple(joints), base)
