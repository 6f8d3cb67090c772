"""The fully expanded Lagrangian: a naive TEST ORACLE for M, C and G of small arms.

Deliberately independent of :mod:`derive.dynamics` (no joint frames, no composite inertias,
no recursions) and deliberately slow: the world-frame DH transforms are multiplied out as
sympy matrices, every velocity comes from differentiating a position or a rotation, and
M, C, G are read off the energies by differentiation.  Use it for n <= 3 only.

    T = 1/2 sum_i (m_i |v_ci|^2 + w_i^T R_i I_ci R_i^T w_i),   V = -sum_i m_i g . p_ci
    M = d^2 T / d dq^2,   C_ij = sum_k Gamma_ijk dq_k,   G = dV/dq
    Gamma_ijk = 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i)
"""
from __future__ import annotations

import sympy as sp

from .symbolic import Chain, sin_cos


def dh_transform(dh: str, link, q) -> sp.Matrix:
    """^{i-1}T_i: standard Rz(theta) Tz(d) Tx(a) Rx(alpha); modified Rx(alpha) Tx(a) Rz(theta) Tz(d)."""
    def rot(axis, c, s):
        R = sp.eye(4)
        i, j = {"x": (1, 2), "z": (0, 1)}[axis]
        R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
        return R

    def shift(x, y, z):
        T = sp.eye(4)
        T[0, 3], T[1, 3], T[2, 3] = x, y, z
        return T

    theta = q + link.offset
    Rz = rot("z", sp.cos(theta), sp.sin(theta))
    Rx = rot("x", *reversed(sin_cos(link.alpha)))
    if dh == "standard":
        return Rz * shift(0, 0, link.d) * shift(link.a, 0, 0) * Rx
    return Rx * shift(link.a, 0, 0) * Rz * shift(0, 0, link.d)


def energies(chain: Chain, q, dq) -> tuple[sp.Expr, sp.Expr]:
    """Kinetic and potential energy (T, V), in the world frame (gravity, given in the base
    frame, is rotated into it; a constant base pose changes neither M, C nor G)."""
    q, dq = sp.Matrix(q), sp.Matrix(dq)
    T = sp.eye(4)
    T[:3, :3], T[:3, 3] = sp.Matrix(chain.base_rotation), sp.Matrix(chain.base_position)
    gravity = T[:3, :3] * sp.Matrix(chain.gravity)
    kinetic = potential = sp.Integer(0)
    for link, qi in zip(chain.links, q):
        T = sp.expand(T * dh_transform(chain.dh, link, qi))   # expanded: keeps terms few
        R, p = T[:3, :3], T[:3, 3]
        body = link.body
        m, h, I_origin = body.mass, sp.Matrix(body.first_moment), sp.Matrix(body.inertia)
        c = h / m if m != 0 else sp.zeros(3, 1)
        I_com = I_origin - m * ((c.T * c)[0] * sp.eye(3) - c * c.T)   # parallel-axis theorem
        p_com = p + R * c
        v = sp.expand(p_com.jacobian(q) * dq)
        R_dot = sum((R.diff(qk) * dqk for qk, dqk in zip(q, dq)), sp.zeros(3, 3))
        W = R_dot * R.T                                               # skew(w) = dR/dt R^T
        w = sp.expand(sp.Matrix([W[2, 1], W[0, 2], W[1, 0]]))
        kinetic += sp.expand((m * (v.T * v)[0] + (w.T * R * I_com * R.T * w)[0]) / 2)
        potential -= m * (gravity.T * p_com)[0]
    return kinetic, potential


def expanded_lagrangian(chain: Chain, q, dq) -> tuple[sp.Matrix, sp.Matrix, sp.Matrix]:
    """(M, C, G) as sympy matrices from the expanded energies: the naive oracle (slow, n <= 3)."""
    n = chain.dof
    kinetic, potential = energies(chain, q, dq)
    M = sp.hessian(kinetic, list(dq))
    dM = [M.diff(qk) for qk in q]
    C = sp.Matrix(n, n, lambda i, j: sum(
        (dM[k][i, j] + dM[j][i, k] - dM[i][j, k]) * dq[k] / 2 for k in range(n)))
    G = sp.Matrix([potential]).jacobian(list(q)).T
    return M, C, G
