"""Spatial algebra on pairs of 3-vectors (Featherstone, *Rigid Body Dynamics Algorithms*,
2008): motion vectors (omega, v), force vectors (n, f), rigid transforms (R, p) and spatial
inertias about a frame origin, with rotations about z written out for joint frames."""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from ..canonical import minus, plus, times
from .chain import Transform
from .graph import (
    Graph,
    add,
    cross,
    dot,
    matmul,
    matTvec,
    matvec,
    scale,
    sub,
    transpose,
)


@dataclass(frozen=True)
class Inertia:
    """Spatial inertia about a frame origin: mass, first moment h = m c, rotational inertia."""
    mass: sp.Expr
    h: list
    rot: list   # 3x3 symmetric


def rotz(c, s, v):
    return [minus(times(c, v[0]), times(s, v[1])), plus(times(s, v[0]), times(c, v[1])), v[2]]


def rotz_T(c, s, v):
    return [plus(times(c, v[0]), times(s, v[1])), minus(times(c, v[1]), times(s, v[0])), v[2]]


def rotz_matrix(c, s, A):
    """Rz A Rz^T for a general 3x3 A."""
    columns = [rotz(c, s, [A[0][j], A[1][j], A[2][j]]) for j in range(3)]
    rows = [[columns[j][r] for j in range(3)] for r in range(3)]
    return [rotz(c, s, row) for row in rows]


# ---- spatial operations --------------------------------------------------------------------

def motion_through(X: Transform, w, v):
    """^cX_p for a rigid transform X = ^pT_c: motion vector of the parent in child coordinates."""
    return matTvec(X.R, w), matTvec(X.R, add(v, cross(w, X.p)))


def force_through(X: Transform, n, f):
    """^pX_c^*: force vector of the child in parent coordinates."""
    Rf = matvec(X.R, f)
    return add(matvec(X.R, n), cross(X.p, Rf)), Rf


def apply_inertia(I: Inertia, w, v):
    return add(matvec(I.rot, w), cross(I.h, v)), sub(scale(I.mass, v), cross(I.h, w))


def motion_dot_force(w, v, n, f):
    return dot(w, n) + dot(v, f)


def inertia_through(X: Transform, I: Inertia) -> Inertia:
    """^pX_c^* I ^cX_p for X = ^pT_c = (R, p): with h' = R h,
    I_O' = R I R^T - (p h'^T + h' p^T - 2 p.h' 1) - m (p p^T - p.p 1)."""
    R, p, m = X.R, X.p, I.mass
    hr = matvec(R, I.h)
    RIRt = matmul(matmul(R, I.rot), transpose(R))
    ph, pp = dot(p, hr), dot(p, p)
    rot = [[RIRt[i][j] - p[i] * hr[j] - hr[i] * p[j] - m * p[i] * p[j]
            + ((2 * ph + m * pp) if i == j else 0) for j in range(3)] for i in range(3)]
    return Inertia(m, add(hr, scale(m, p)), rot)


def inertia_rotz(g: Graph, c2, s2, I: Inertia, c, s) -> Inertia:
    """Rz I Rz^T in the double-angle form (c2 = cos 2theta, s2 = sin 2theta): 14 operations
    instead of about 40, and no sin^2 + cos^2 left for a simplifier to find."""
    r = I.rot
    mean, half = g.let((r[0][0] + r[1][1]) / 2), g.let((r[0][0] - r[1][1]) / 2)
    x = g.let(half * c2 - r[0][1] * s2)
    xy = g.let(half * s2 + r[0][1] * c2)
    xz, yz = g.let(c * r[0][2] - s * r[1][2]), g.let(s * r[0][2] + c * r[1][2])
    rot = [[g.let(mean + x), xy, xz], [xy, g.let(mean - x), yz], [xz, yz, r[2][2]]]
    return Inertia(I.mass, g.vec(rotz(c, s, I.h)), rot)


def inertia_sum(g: Graph, a: Inertia, b: Inertia) -> Inertia:
    return Inertia(g.let(a.mass + b.mass), g.vec(add(a.h, b.h)),
                   g.mat([[a.rot[i][j] + b.rot[i][j] for j in range(3)] for i in range(3)]))


def split_axisymmetric(I: Inertia) -> tuple[Inertia, Inertia]:
    """I = kept + moved with moved = (m, (0, 0, h_z), I_yy (1 - z z^T)): moved is unchanged
    by Rz and moved S = 0 for S = (z, 0), so neither its kinetic nor its potential energy
    depends on the joint angle or rate, and it may ride on the parent link instead, with the
    same torques (Khalil's grouping of YY, MZ and M; Gautier & Khalil, 1990)."""
    (xx, xy, xz), (_, yy, yz), (_, _, zz) = I.rot
    kept = Inertia(0, [I.h[0], I.h[1], 0], [[xx - yy, xy, xz], [xy, 0, yz], [xz, yz, zz]])
    moved = Inertia(I.mass, [0, 0, I.h[2]], [[yy, 0, 0], [0, yy, 0], [0, 0, 0]])
    return kept, moved


def split_rotational(I: Inertia) -> tuple[Inertia, Inertia]:
    """I = kept + moved with moved = (0, 0, I_O): behind a prismatic joint the body keeps the
    parent's orientation, so its rotational energy 1/2 w^T I_O w depends on neither the joint
    displacement nor its rate (a spatial inertia with zero mass and first moment is the same
    about every point), and it may ride on the parent (Khalil & Dombre 2002, sec. 12.5.2)."""
    kept = Inertia(I.mass, list(I.h), [[0, 0, 0], [0, 0, 0], [0, 0, 0]])
    moved = Inertia(0, [0, 0, 0], [list(r) for r in I.rot])
    return kept, moved


def plain_sum(a: Inertia, b: Inertia) -> Inertia:
    return Inertia(a.mass + b.mass, add(a.h, b.h), [add(ra, rb) for ra, rb in zip(a.rot, b.rot)])


Z_AXIS = ([0, 0, 1], [0, 0, 0])
