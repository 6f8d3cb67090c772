"""The fully expanded Lagrangian: a naive TEST ORACLE for M, C and G of small arms (n <= 3).

Deliberately independent of :mod:`derive.mechanics` (no chain of joints, no joint frames, no
spatial algebra, no composite inertias, no recursions): it reads the DH table itself, and the
DH transforms are multiplied out from the base frame
(where the robot's gravity is given; a constant base pose changes neither M, C nor G), every
velocity is the time derivative of a position or a rotation, and M, C, G are read off the
energies by differentiation:

    T = 1/2 sum_i (m_i |v_ci|^2 + w_i^T R_i I_ci R_i^T w_i),   V = -sum_i m_i g . p_ci
    M = d^2 T / d dq^2,   C_ij = sum_k Gamma_ijk dq_k,   G = dV/dq
    Gamma_ijk = 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i)

Everything is a polynomial in dq and in the sines and cosines s_i, c_i of the joint angles
theta_i = q_i + offset_i (and of the twists not a multiple of pi/2), so it is computed in a
sympy polynomial ring, reduced modulo s^2 + c^2 = 1 after every product: a unique normal
form, so terms cancel exactly and no simplifier has to find the identity, with
d/dq_i = c_i d/ds_i - s_i d/dc_i.  (The same steps on plain sympy expressions take from
one to several minutes for a 3-joint arm; in the ring, about a second.)  The results are
returned as sympy matrices in sin(q_i + offset_i), cos(q_i + offset_i) and dq.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp
from sympy.polys.constructor import construct_domain
from sympy.polys.orderings import lex
from sympy.polys.rings import ring
from talon_robotics.derive.mechanics.chain import Body, add_point_mass, body_from_com
from talon_robotics.derive.mechanics.graph import number, sin_cos


@dataclass(frozen=True)
class OracleLink:
    """One DH row and its link's inertial parameters about the DH frame's origin."""
    dh: str
    a: sp.Expr
    alpha: sp.Expr
    d: sp.Expr
    offset: sp.Expr
    body: Body


def oracle_links(robot) -> list[OracleLink]:
    """The DH table of a robot file with exact numbers; the payload rides on the last link."""
    links = []
    for i, j in enumerate(robot.joints):
        body = body_from_com(number(j.mass), [number(x) for x in j.com],
                             [[number(x) for x in row] for row in j.inertia])
        if i == robot.dof - 1 and robot.payload.mass > 0:
            body = add_point_mass(body, number(robot.payload.mass), [number(x) for x in robot.payload.com])
        links.append(OracleLink(robot.dh, number(j.a), number(j.alpha), number(j.d), number(j.offset), body))
    return links


def dh_transform(dh: str, link, s, c, sa, ca) -> sp.Matrix:
    """^{i-1}T_i with sin, cos of theta = (s, c) and of the twist = (sa, ca): standard
    Rz(theta) Tz(d) Tx(a) Rx(alpha), modified Rx(alpha) Tx(a) Rz(theta) Tz(d)."""
    Rz = sp.Matrix([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])
    Rx = sp.Matrix([[1, 0, 0, 0], [0, ca, -sa, 0], [0, sa, ca, 0], [0, 0, 0, 1]])
    Tx, Tz = sp.eye(4), sp.eye(4)
    Tx[0, 3], Tz[2, 3] = link.a, link.d
    return Rz * Tz * Tx * Rx if dh == "standard" else Rx * Tx * Rz * Tz


def com_and_inertia(body):
    """(mass, com in frame i, inertia about the com) from the frame-origin Body."""
    m, h, I_origin = body.mass, sp.Matrix(body.first_moment), sp.Matrix(body.inertia)
    com = h / m if m != 0 else sp.zeros(3, 1)
    return m, com, I_origin - m * ((com.T * com)[0] * sp.eye(3) - com * com.T)  # parallel axis


def expanded_lagrangian(links, gravity, q, dq) -> tuple[sp.Matrix, sp.Matrix, sp.Matrix]:
    """(M, C, G) as sympy matrices from the expanded energies: the naive oracle (slow, n <= 3)."""
    n = len(links)
    s, c = sp.symbols(f"s:{n}", real=True), sp.symbols(f"c:{n}", real=True)
    values = {}                      # (sine, cosine) generator pairs -> what they stand for
    for i, (link, qi) in enumerate(zip(links, q)):
        values[s[i]], values[c[i]] = sp.sin(qi + link.offset), sp.cos(qi + link.offset)
    twists = []
    for i, link in enumerate(links):
        # A float sine and cosine satisfy sa^2 + ca^2 = 1 only to round-off, and then
        # nothing cancels: such a twist is a generator pair too.
        sa, ca = sin_cos(link.alpha)
        if not (sa.is_Integer and ca.is_Integer):
            names = sp.symbols(f"sa{i} ca{i}", real=True)
            values.update(zip(names, (sa, ca)))
            sa, ca = names
        twists.append((sa, ca))
    bodies = [com_and_inertia(link.body) for link in links]
    gravity = sp.Matrix([number(x) for x in gravity])
    constants = [*gravity, *(x for link in links for x in (link.a, link.d)),
                 *(x for m, com, I in bodies for x in (m, *com, *I))]
    P, *_ = ring(list(values) + list(dq), construct_domain(constants, field=True)[0], lex)
    pairs = list(values)
    # Lex order with each sine before its cosine: the leading terms s^2 are coprime, so
    # these relations are a Groebner basis and the remainder is a normal form.
    unit_circle = [P(x) ** 2 + P(y) ** 2 - 1 for x, y in zip(pairs[::2], pairs[1::2])]
    half, dqs = P(sp.Rational(1, 2)), [P(x) for x in dq]

    def reduce(f):
        return f.rem(unit_circle)

    def matrix(A):
        return np.array([[P(x) for x in row] for row in A.tolist()], dtype=object)

    def d_dq(f, i):
        return reduce(P(c[i]) * f.diff(P(s[i])) - P(s[i]) * f.diff(P(c[i])))

    def d_dt(f):
        return sum((d_dq(f, k) * dqs[k] for k in range(n)), P(0))

    def each(op, A):
        return np.vectorize(op, otypes=[object])(A)

    frame, kinetic, potential = matrix(sp.eye(4)), P(0), P(0)
    for i, (m, com, I_com) in enumerate(bodies):
        A = dh_transform(links[i].dh, links[i], s[i], c[i], *twists[i])
        frame = each(reduce, frame @ matrix(A))                 # ^0T_i
        R, p_com = frame[:3, :3], frame[:3, 3] + frame[:3, :3] @ matrix(com)[:, 0]
        v = each(d_dt, p_com)                                    # v = (dp/dq) dq
        W = each(reduce, R.T @ each(d_dt, R))                    # skew(R^T w) = R^T dR/dt
        w_body = np.array([W[2, 1], W[0, 2], W[1, 0]])
        # w^T R I R^T w = (R^T w)^T I (R^T w)
        kinetic += reduce(half * (P(m) * (v @ v) + w_body @ matrix(I_com) @ w_body))
        potential -= P(m) * (matrix(gravity)[:, 0] @ p_com)

    M = [[kinetic.diff(dqs[j]).diff(dqs[k]) for k in range(n)] for j in range(n)]
    dM = [[[d_dq(M[i][j], k) for k in range(n)] for j in range(n)] for i in range(n)]  # dM_ij/dq_k
    C = [[half * sum(((dM[i][j][k] + dM[i][k][j] - dM[j][k][i]) * dqs[k] for k in range(n)), P(0))
          for j in range(n)] for i in range(n)]
    G = [[d_dq(potential, i)] for i in range(n)]

    def to_sympy(rows):
        return sp.Matrix([[f.as_expr().xreplace(values) for f in row] for row in rows])
    return to_sympy(M), to_sympy(C), to_sympy(G)
