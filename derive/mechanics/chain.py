"""The robot as the mechanics stage sees it: a serial chain of joints, each a constant
transform from its parent link, a motion along or about its own z axis, and a constant
transform to its link, with the link's inertial parameters as sympy values.

Every input convention maps into this once (:mod:`derive.mechanics.dh` for DH tables,
:func:`chain_from_urdf_path` for URDF), so kinematics and dynamics never branch on where a
robot came from:

    link frame i = link frame i-1 . before_i . motion_i(q_i + offset_i) . after_i

with motion = Rz for a revolute joint and Tz for a prismatic one.  The joint frame
J_i = link frame i-1 . before_i . motion_i is where joint i moves along or about z; the
dynamics run in joint frames, the kinematics in link frames.  Fixed joints (URDF) never
reach the chain: :func:`merge_fixed` folds each into its parent link (transform and inertia)
when the chain is built.  Constants stay exact sympy numbers (or symbols, when a caller
derives with symbolic parameters), so zeros and ones fold away.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import sympy as sp

from .graph import add, dot, matadd, matmul, matvec, number, sin_cos, snap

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


REVOLUTE, PRISMATIC, FIXED = "revolute", "prismatic", "fixed"


@dataclass(frozen=True)
class Joint:
    """One joint and the link it moves: Rz(q + offset) for a revolute joint, Tz(q + offset)
    for a prismatic one (fixed joints only before :func:`merge_fixed`)."""
    before: Transform        # link frame i-1 -> joint frame J_i (at q = -offset)
    after: Transform         # joint frame J_i, after the motion -> link frame i
    offset: sp.Expr          # added to q_i in the joint angle (or displacement)
    body: Body               # the link, in link frame i
    viscous: sp.Expr
    coulomb: sp.Expr
    kind: str = REVOLUTE

    @property
    def prismatic(self) -> bool:
        return self.kind == PRISMATIC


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


def inverse(t: Transform) -> Transform:
    Rt = [[t.R[j][i] for j in range(3)] for i in range(3)]
    return Transform(Rt, [-x for x in matvec(Rt, t.p)])


def body_through(t: Transform, body: Body) -> Body:
    """A body given in a child frame, expressed in the parent frame of t = ^pT_c: the
    parallel-axis term and R I R^T (never R I alone)."""
    from .spatial import Inertia, inertia_through
    if t.is_identity:
        return body
    moved = inertia_through(t, Inertia(body.mass, list(body.first_moment), [list(r) for r in body.inertia]))
    return Body(moved.mass, tuple(moved.h), tuple(tuple(r) for r in moved.rot))


def body_sum(a: Body, b: Body) -> Body:
    return Body(a.mass + b.mass, tuple(add(a.first_moment, b.first_moment)),
                tuple(tuple(r) for r in matadd(a.inertia, b.inertia)))


def merge_fixed(joints) -> tuple[Joint, ...]:
    """Fold every fixed joint into its parent link: the child's body moves into the parent's
    link frame and the fixed transform into the next joint's `before` (or, after the last
    movable joint, into its `after`, the tip frame).  Bodies on the fixed base are dropped:
    they never move."""
    movable, carried = [], IDENTITY     # carried: last movable link frame -> current link frame
    for joint in joints:
        if joint.kind != FIXED:
            movable.append(replace(joint, before=compose(carried, joint.before)))
            carried = IDENTITY
            continue
        carried = compose(carried, compose(joint.before, joint.after))
        if movable:
            last = movable[-1]
            movable[-1] = replace(last, body=body_sum(last.body, body_through(carried, joint.body)))
    if not movable:
        raise ValueError("the chain has no movable joint")
    if not carried.is_identity:     # the tip link lies beyond the last movable link
        last = movable[-1]
        movable[-1] = replace(last, after=compose(last.after, carried),
                              body=body_through(inverse(carried), last.body))
    return tuple(movable)


def axis_rotation(axis) -> list:
    """A constant rotation Q with Q e_z = axis (a unit 3-vector of floats), so that a joint
    about or along any axis becomes one along z of the frame origin . Q.  Exact (entries 0
    and +-1) when the axis is a coordinate axis; else the shortest rotation taking z to it."""
    a = [float(x) for x in axis]
    for k in range(3):
        for sign in (1, -1):
            if all(abs(a[i] - (sign if i == k else 0)) < 1e-12 for i in range(3)):
                return _coordinate_axis_rotation(k, sign)
    x, y, z = a
    # Rodrigues with k = (z x a)/|z x a|, cos = z, sin = |z x a|: written out, no division by sin.
    f = 1 / (1 + z)          # z > -1 here: -z is a coordinate axis
    Q = [[1 - f * x * x, -f * x * y, x], [-f * x * y, 1 - f * y * y, y], [-x, -y, z]]
    return [[number(v) for v in row] for row in Q]


def _coordinate_axis_rotation(k: int, sign: int) -> list:
    """Rotations by 0, pi or +-pi/2 about a coordinate axis, with integer entries."""
    I = sp.Integer
    if k == 2:
        return [[I(1), I(0), I(0)], [I(0), I(sign), I(0)], [I(0), I(0), I(sign)]]
    if k == 0:     # Ry(sign pi/2)
        return [[I(0), I(0), I(sign)], [I(0), I(1), I(0)], [I(-sign), I(0), I(0)]]
    return [[I(1), I(0), I(0)], [I(0), I(0), I(sign)], [I(0), I(-sign), I(0)]]   # Rx(-sign pi/2)


def chain_from_robot(robot) -> Chain:
    """A validated robot (:class:`derive.input.robot.Robot`, DH or URDF) as a chain of sympy
    numbers; the payload rides on the last link."""
    joints = _urdf_joints(robot) if robot.dh == "urdf" else _dh_joints(robot)
    if robot.payload.mass > 0:
        last = joints[-1]
        joints[-1] = replace(last, body=add_point_mass(last.body, number(robot.payload.mass),
                                                       [number(x) for x in robot.payload.com]))
    base = Transform([list(r) for r in rpy_matrix(robot.base.rpy)], [number(x) for x in robot.base.position])
    return Chain(robot.name, tuple(number(g) for g in robot.gravity), tuple(joints), base)


def _body(link) -> Body:
    return body_from_com(number(link.mass), [number(x) for x in link.com],
                         [[number(x) for x in row] for row in link.inertia])


def _dh_joints(robot) -> list:
    from .dh import dh_joint
    return [dh_joint(robot.dh, number(j.a), number(j.alpha), number(j.d), number(j.offset), _body(j),
                     number(j.friction.viscous), number(j.friction.coulomb), j.type, number(j.theta))
            for j in robot.joints]


def _urdf_joints(robot) -> list:
    """Each URDF joint on the path: before = origin . Q, after = Q^T (Q e_z = axis), the
    child link's bodies (its own inertial and any locked subtree) summed in its frame."""
    joints = []
    for j in robot.path:
        origin = _numeric_transform(j.origin)
        body = Body(sp.Integer(0), (sp.Integer(0),) * 3, ((sp.Integer(0),) * 3,) * 3)
        for placement, link in j.bodies:
            body = body_sum(body, body_through(_numeric_transform(placement), _body(link)))
        if j.type == FIXED:
            before, after = origin, IDENTITY
        else:
            Q = axis_rotation(j.axis)
            q_frame = Transform(Q, [sp.Integer(0)] * 3)
            before, after = compose(origin, q_frame), inverse(q_frame)
        joints.append(Joint(before, after, sp.Integer(0), body, number(j.friction.viscous),
                            number(j.friction.coulomb), j.type))
    return list(merge_fixed(joints))


URDF_SNAP = 1e-10   # URDFs write pi/2 as 1.57079632679: cos = 4.9e-12


def _numeric_transform(pose) -> Transform:
    """A pose (R as 3 rows, p) of floats as exact numbers, rotation entries within 1e-10 of
    0 or +-1 snapped (a URDF rpy of pi/2 must give exactly 0 so that whole terms vanish)."""
    R, p = pose
    return Transform([[snap(x, URDF_SNAP) for x in row] for row in R], [number(x) for x in p])
