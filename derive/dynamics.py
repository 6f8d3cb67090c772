"""Rigid-body dynamics of a serial revolute chain: M(q), C(q, dq), G(q), friction, inverse and
forward dynamics, derived symbolically in link-local frames.

The Lagrangian is the spine, made compact (Featherstone, *Rigid Body Dynamics Algorithms*,
2008; Echeandia & Wensing, arXiv:2010.01033):

* M(q) is the Hessian of the kinetic energy T = 1/2 sum_i v_i^T I_i v_i, i.e.
  M = sum_i J_i^T I_i J_i.  Summing each link's inertia into its parent first (composite
  inertias) evaluates that sum in O(n^2) without ever expanding T.
* C(q, dq) is the Christoffel-consistent Coriolis matrix, C = sum_i J_i^T (I_i dJ_i + B_i J_i)
  with B_i = 1/2 [v_i x* I_i + (I_i v_i) xbar* - I_i v_i x], which makes dM/dt - 2C skew; it is
  computed by composite sums of I_i and B_i, never by differentiating M.
* G(q) is the gradient of the potential V = -sum_i m_i g . p_ci, from each subtree's mass and
  first moment of mass.
* Inverse dynamics is the recursive Newton-Euler algorithm (the fast route, and an
  independent cross-check of M, C and G in the tests), in the classical form with origin
  accelerations and on grouped inertial parameters (Khalil & Dombre, *Modeling,
  Identification and Control of Robots*, 2002, ch. 9 and 12).

Spatial vectors are pairs of 3-vectors: motion (omega, v) and force (n, f), in the
coordinates of the link frame they belong to.  Every entry is bound in the Graph.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .kinematics import LinkTransform, joint_trig
from .symbolic import (Chain, Graph, add, cross, dot, matTvec, matmul, matvec, scale, sin_cos,
                       sub, transpose)

ZERO3 = (0, 0, 0)


@dataclass(frozen=True)
class Inertia:
    """Spatial inertia about a frame origin: mass, first moment h = m c, rotational inertia."""
    mass: sp.Expr
    h: list
    rot: list   # 3x3 symmetric


# ---- joint frames ---------------------------------------------------------------------------
#
# Dynamics run in joint frames J_i: frame i-1 rotated by the joint angle, so that every joint
# turns about its own z axis, S_i = (z, 0), and every link transform is a constant P_i followed
# by Rz(theta_i).  Modified DH: P_i = Rx(alpha_i) Tx(a_i) Tz(d_i).  Standard DH: frame i =
# J_i K_i with K_i = Tz(d_i) Tx(a_i) Rx(alpha_i), so P_i = K_{i-1} and link i's inertia is
# moved from frame i to J_i once, numerically.  Constants fold into numbers, and Rz is sparse.

@dataclass(frozen=True)
class JointLink:
    P: LinkTransform      # constant transform J_{i-1} -> (J_i before the rotation)
    c: sp.Expr            # cos(theta_i)
    s: sp.Expr            # sin(theta_i)


def constant_transform(dh: str, link) -> LinkTransform:
    sa, ca = sin_cos(link.alpha)
    if dh == "modified":      # Rx(alpha) Tx(a) Tz(d)
        return LinkTransform([[1, 0, 0], [0, ca, -sa], [0, sa, ca]], [link.a, -sa * link.d, ca * link.d])
    # standard K: Tz(d) Tx(a) Rx(alpha)
    return LinkTransform([[1, 0, 0], [0, ca, -sa], [0, sa, ca]], [link.a, 0, link.d])


IDENTITY = LinkTransform([[1, 0, 0], [0, 1, 0], [0, 0, 1]], [0, 0, 0])


def rotz(c, s, v):
    return [c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]]


def rotz_T(c, s, v):
    return [c * v[0] + s * v[1], c * v[1] - s * v[0], v[2]]


def rotz_matrix(c, s, A):
    """Rz A Rz^T for a general 3x3 A."""
    columns = [rotz(c, s, [A[0][j], A[1][j], A[2][j]]) for j in range(3)]
    rows = [[columns[j][r] for j in range(3)] for r in range(3)]
    return [rotz(c, s, row) for row in rows]


# ---- spatial operations --------------------------------------------------------------------

def motion_through(X: LinkTransform, w, v):
    """^cX_p for a rigid transform X = ^pT_c: motion vector of the parent in child coordinates."""
    return matTvec(X.R, w), matTvec(X.R, add(v, cross(w, X.p)))


def force_through(X: LinkTransform, n, f):
    """^pX_c^*: force vector of the child in parent coordinates."""
    Rf = matvec(X.R, f)
    return add(matvec(X.R, n), cross(X.p, Rf)), Rf


def apply_inertia(I: Inertia, w, v):
    return add(matvec(I.rot, w), cross(I.h, v)), sub(scale(I.mass, v), cross(I.h, w))


def motion_dot_force(w, v, n, f):
    return dot(w, n) + dot(v, f)


def inertia_through(X: LinkTransform, I: Inertia) -> Inertia:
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


def body_inertia(chain: Chain, i: int) -> Inertia:
    """Link i's inertia in joint frame J_i."""
    b = chain.links[i].body
    I = Inertia(b.mass, list(b.first_moment), [list(r) for r in b.inertia])
    if chain.dh == "standard":
        I = inertia_through(constant_transform("standard", chain.links[i]), I)
    return I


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


def plain_sum(a: Inertia, b: Inertia) -> Inertia:
    return Inertia(a.mass + b.mass, add(a.h, b.h), [add(ra, rb) for ra, rb in zip(a.rot, b.rot)])


Z_AXIS = ([0, 0, 1], [0, 0, 0])


# ---- the model ----------------------------------------------------------------------------

class Dynamics:
    """Symbolic dynamics of one chain at symbolic joint values q (all functions share one
    graph, hence their intermediates)."""

    def __init__(self, graph: Graph, chain: Chain, q):
        self.g, self.chain, self.n = graph, chain, chain.dof
        trig = joint_trig(graph, chain, q)
        self.links = []
        for i, (s, c) in enumerate(trig):
            if chain.dh == "modified":
                P = constant_transform("modified", chain.links[i])
            else:
                P = IDENTITY if i == 0 else constant_transform("standard", chain.links[i - 1])
            self.links.append(JointLink(P, c, s))
        self.double_angle = [(graph.let(1 - 2 * s * s), graph.let(2 * s * c)) for s, c in trig]
        self.bodies = [body_inertia(chain, i) for i in range(self.n)]
        self._composites = None
        self.grouped = self._grouped_bodies()

    def _grouped_bodies(self) -> list[Inertia]:
        """Each body with its joint-invariant part moved to the parent, tip to base (the fixed
        base drops it): zero mass, h_z and I_yy per link make every recursion cheaper (parents
        are dense anyway).  M(q) and the potential are unchanged, hence so are C (its
        Christoffel symbols come from M alone) and G; the Pinocchio tests check all four."""
        grouped, carried = [None] * self.n, None
        for i in reversed(range(self.n)):
            body = self.bodies[i] if carried is None else plain_sum(self.bodies[i], carried)
            grouped[i], moved = split_axisymmetric(body)
            carried = inertia_through(self.links[i].P, moved)
        return grouped

    # elementary moves between joint frames, each result bound in the graph
    def to_child(self, i, w, v):
        L = self.links[i]
        w, v = motion_through(L.P, w, v)
        return self.g.vec(rotz_T(L.c, L.s, w)), self.g.vec(rotz_T(L.c, L.s, v))

    def to_parent(self, i, n, f):
        L = self.links[i]
        n, f = self.g.vec(rotz(L.c, L.s, n)), self.g.vec(rotz(L.c, L.s, f))
        n, f = force_through(L.P, n, f)
        return self.g.vec(n), self.g.vec(f)

    def inertia_to_parent(self, i, I: Inertia) -> Inertia:
        L = self.links[i]
        I = inertia_rotz(self.g, *self.double_angle[i], I, L.c, L.s)
        I = inertia_through(L.P, I)
        return Inertia(I.mass, self.g.vec(I.h), self.g.mat(I.rot))

    def composites(self) -> list[Inertia]:
        """Composite inertias I^C_i of links i..n, in J_i."""
        if self._composites is None:
            comp = [None] * self.n
            for i in reversed(range(self.n)):
                own = self.grouped[i]
                comp[i] = own if i == self.n - 1 else inertia_sum(
                    self.g, own, self.inertia_to_parent(i + 1, comp[i + 1]))
            self._composites = comp
        return self._composites

    def _up_the_chain(self, i, force):
        """Yield (j, force in J_j) for the ancestors j < i of link i."""
        n, f = force
        for j in reversed(range(i)):
            n, f = self.to_parent(j + 1, n, f)
            yield j, (n, f)

    def mass_matrix(self):
        M = [[0] * self.n for _ in range(self.n)]
        for i, Ic in enumerate(self.composites()):
            F = tuple(self.g.vec(x) for x in apply_inertia(Ic, *Z_AXIS))
            M[i][i] = self.g.let(F[0][2])
            for j, Fj in self._up_the_chain(i, F):
                M[i][j] = M[j][i] = self.g.let(Fj[0][2])
        return M

    def gravity_torque(self):
        """G_j = z . (h^C_j x a_j) with a_j = -g in J_j: the gradient of the potential energy."""
        G, g_frame = [], list(self.chain.gravity)
        for j, Ic in enumerate(self.composites()):
            L = self.links[j]
            g_frame = self.g.vec(rotz_T(L.c, L.s, matTvec(L.P.R, g_frame)))
            a = [-x for x in g_frame]
            G.append(self.g.let(cross(Ic.h, a)[2]))
        return G

    def friction_torque(self, dq):
        return [self.g.let(l.viscous * dqi + l.coulomb * sp.sign(dqi))
                for l, dqi in zip(self.chain.links, dq)]

    def velocities(self, dq):
        """Joint-frame spatial velocities v_i and the axis rates dS_i = v_i x S_i."""
        w, v = [0, 0, 0], [0, 0, 0]
        vel, dS = [], []
        for i in range(self.n):
            w, v = self.to_child(i, w, v)
            w = self.g.vec(add(w, [0, 0, dq[i]]))
            vel.append((w, v))
            dS.append(([w[1], -w[0], 0], [v[1], -v[0], 0]))
        return vel, dS

    def rnea(self, dq, ddq, gravity=True):
        """tau = M ddq + C dq (+ G): recursive Newton-Euler in the classical form (Luh, Walker
        & Paul 1980), gravity as a base acceleration.  It carries w, dw and the acceleration a
        of each frame origin, not the linear velocity, which the torques never need."""
        g = self.g
        w, dw, a = [0, 0, 0], [0, 0, 0], ([-x for x in self.chain.gravity] if gravity else [0, 0, 0])
        forces = []
        for i in range(self.n):
            w, dw, a = self._accelerate(i, w, dw, a, dq[i], ddq[i])
            forces.append(self._body_force(self.grouped[i], w, dw, a))
        tau = [0] * self.n
        for i in reversed(range(self.n)):
            n, f = forces[i]
            tau[i] = g.let(n[2])
            if i > 0:
                pn, pf = self.to_parent(i, n, f)
                forces[i - 1] = (g.vec(add(forces[i - 1][0], pn)), g.vec(add(forces[i - 1][1], pf)))
        return tau

    def _accelerate(self, i, w, dw, a, dqi, ddqi):
        """w, dw and origin acceleration a of J_i from those of J_{i-1}:
        a_i = R^T (a + W p), dw_i = R^T dw + z ddq_i + w_i x z dq_i (R = P.R Rz)."""
        g, L = self.g, self.links[i]
        a = matTvec(L.P.R, add(a, matvec(self._tangential(w, dw), L.P.p)))
        w, dw = matTvec(L.P.R, w), matTvec(L.P.R, dw)
        a = g.vec(rotz_T(L.c, L.s, a))
        w = g.vec(add(rotz_T(L.c, L.s, w), [0, 0, dqi]))
        dw = g.vec(add(rotz_T(L.c, L.s, dw), [w[1] * dqi, -w[0] * dqi, ddqi]))
        return w, dw, a

    def _tangential(self, w, dw):
        """W = [dw x] + [w x]^2, so that dw x r + w x (w x r) = W r: built once per link and
        applied to both the next origin p and the first moment h (fewer products than two
        double cross products)."""
        g = self.g
        sq = [g.let(x * x) for x in w]
        xy, xz, yz = g.let(w[0] * w[1]), g.let(w[0] * w[2]), g.let(w[1] * w[2])
        return g.mat([[-(sq[1] + sq[2]), xy - dw[2], xz + dw[1]],
                      [xy + dw[2], -(sq[0] + sq[2]), yz - dw[0]],
                      [xz - dw[1], yz + dw[0], -(sq[0] + sq[1])]])

    def _body_force(self, I: Inertia, w, dw, a):
        """Force and moment about the frame origin: f = m a + W h, n = I dw + w x I w + h x a."""
        g = self.g
        Iw = g.vec(matvec(I.rot, w))
        f = add(scale(I.mass, a), matvec(self._tangential(w, dw), I.h))
        n = add(matvec(I.rot, dw), add(cross(w, Iw), cross(I.h, a)))
        return g.vec(n), g.vec(f)

    def inverse_dynamics(self, dq, ddq):
        return [self.g.let(t + f) for t, f in zip(self.rnea(dq, ddq), self.friction_torque(dq))]

    def coriolis_matrix(self, dq):
        """Christoffel-consistent C(q, dq) (Echeandia & Wensing 2021, Algorithm 1, in joint
        frames).  For one body B = [[B11, 0], [-f x, 0]] with f = m v - h x w its momentum, so a
        composite B is a 3x3 block and a 3-vector."""
        g, n = self.g, self.n
        vel, dS = self.velocities(dq)
        B = [self._body_b(i, *vel[i]) for i in range(n)]
        for i in reversed(range(1, n)):                 # composite B^C, tip to base
            B[i - 1] = self._b_sum(B[i - 1], self._b_to_parent(i, B[i]))
        C = [[0] * n for _ in range(n)]
        for j, Ic in enumerate(self.composites()):
            B11, mom = B[j]
            isd = apply_inertia(Ic, *dS[j])
            # F1 = I^C dS + B^C S, F2 = I^C S, F3 = B^C^T S, with S = (z, 0)
            F1 = (g.vec(add(isd[0], [B11[0][2], B11[1][2], B11[2][2]])),
                  g.vec(sub(isd[1], [mom[1], -mom[0], 0])))
            F2 = tuple(g.vec(x) for x in apply_inertia(Ic, *Z_AXIS))
            F3 = (list(B11[2]), [0, 0, 0])
            C[j][j] = g.let(F1[0][2])
            ups = zip(self._up_the_chain(j, F1), self._up_the_chain(j, F2), self._up_the_chain(j, F3))
            for (i, F1i), (_, F2i), (_, F3i) in ups:
                C[i][j] = g.let(F1i[0][2])
                C[j][i] = g.let(motion_dot_force(*dS[i], *F2i) + F3i[0][2])
        return C

    def _body_b(self, i, w, v):
        """B11 = 1/2 (w x I - I w x - (I w + h x v) x - (v h^T + h v^T - 2 v.h 1)) and f."""
        I = self.grouped[i]
        g = self.g
        nvec = g.vec(add(matvec(I.rot, w), cross(I.h, v)))
        mom = g.vec(sub(scale(I.mass, v), cross(I.h, w)))
        wI = [cross(w, [I.rot[0][j], I.rot[1][j], I.rot[2][j]]) for j in range(3)]  # columns of w x I
        Iw = [cross(w, I.rot[r]) for r in range(3)]      # rows of I w x are -(w x I_row)
        vh = g.let(dot(v, I.h))
        B11 = [[(wI[c][r] + Iw[r][c] - skew3(nvec)[r][c]
                 - v[r] * I.h[c] - I.h[r] * v[c] + (2 * vh if r == c else 0)) / 2
                for c in range(3)] for r in range(3)]
        return g.mat(B11), mom

    def _b_to_parent(self, i, B):
        """Through Rz: B11 -> Rz B11 Rz^T, f -> Rz f; through P = (R, p):
        B11' = R B11 R^T - (R f) p^T + (p . R f) 1, f' = R f."""
        g, L = self.g, self.links[i]
        B11, mom = g.mat(rotz_matrix(L.c, L.s, B[0])), g.vec(rotz(L.c, L.s, B[1]))
        R, p = L.P.R, L.P.p
        Rf = matvec(R, mom)
        RBRt = matmul(matmul(R, B11), transpose(R))
        pRf = dot(p, Rf)
        rot = [[RBRt[r][c] - Rf[r] * p[c] + (pRf if r == c else 0) for c in range(3)] for r in range(3)]
        return g.mat(rot), g.vec(Rf)

    def _b_sum(self, a, b):
        return (self.g.mat([[a[0][r][c] + b[0][r][c] for c in range(3)] for r in range(3)]),
                self.g.vec(add(a[1], b[1])))

    def forward_dynamics(self, dq, tau):
        """ddq = M^-1 (tau - C dq - G - F), solved by a symbolic LDL^T factorisation with shared
        intermediates (as PyDy: keep M and the forcing separate, never flatten M^-1 F)."""
        bias = self.rnea(dq, [0] * self.n)
        rhs = [self.g.let(t - b - f) for t, b, f in zip(tau, bias, self.friction_torque(dq))]
        return ldlt_solve(self.g, self.mass_matrix(), rhs)


def skew3(v):
    return [[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]]


def ldlt_solve(g: Graph, M, b):
    n = len(b)
    L = [[0] * n for _ in range(n)]
    inv_d = [0] * n
    LD = [[0] * n for _ in range(n)]      # L_ik D_k, reused across rows
    for j in range(n):
        d = g.let(M[j][j] - sum((L[j][k] * LD[j][k] for k in range(j)), sp.Integer(0)))
        inv_d[j] = g.let(1 / d)
        for i in range(j + 1, n):
            LD[i][j] = g.let(M[i][j] - sum((L[i][k] * LD[j][k] for k in range(j)), sp.Integer(0)))
            L[i][j] = g.let(LD[i][j] * inv_d[j])
    y = []
    for i in range(n):
        y.append(g.let(b[i] - sum((L[i][k] * y[k] for k in range(i)), sp.Integer(0))))
    x = [0] * n
    for i in reversed(range(n)):
        x[i] = g.let(y[i] * inv_d[i] - sum((L[k][i] * x[k] for k in range(i + 1, n)), sp.Integer(0)))
    return x
