"""Rigid-body dynamics of a serial chain of revolute and prismatic joints: M(q), C(q, dq), G(q),
friction, inverse and forward dynamics, derived symbolically in link-local frames.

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
coordinates of the link frame they belong to.  Every entry is bound in the Graph.  A revolute
joint's motion subspace is S = (z, 0), a prismatic joint's S = (0, z): the projections onto
S (`_along_axis`) and the moves through the joint (Rz or Tz) are the only places that tell
them apart.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .chain import Chain, Joint, Transform, compose
from .graph import (
    Graph,
    add,
    cross,
    dot,
    matmul,
    matTvec,
    matvec,
    scale,
    skew,
    sub,
    transpose,
)
from .kinematics import joint_trig, translation_z
from .spatial import (
    Z_AXIS,
    Inertia,
    apply_inertia,
    force_through,
    inertia_rotz,
    inertia_sum,
    inertia_through,
    motion_dot_force,
    motion_through,
    plain_sum,
    rotz,
    rotz_matrix,
    rotz_T,
    split_axisymmetric,
    split_rotational,
)


@dataclass(frozen=True)
class JointLink:
    """How joint frame J_i hangs from J_{i-1}: a constant transform P, then Rz(theta_i)
    (revolute) or Tz(d_i) (prismatic).  Dynamics run in joint frames, where every joint
    moves along or about its own z axis: constants fold into numbers, and Rz, Tz are sparse."""
    P: Transform
    c: sp.Expr            # cos(theta_i) (revolute)
    s: sp.Expr            # sin(theta_i) (revolute)
    d: sp.Expr = None     # q_i + offset_i (prismatic)

    @property
    def prismatic(self) -> bool:
        return self.d is not None


PRISMATIC_AXIS = ([0, 0, 0], [0, 0, 1])


def body_in_joint_frame(joint: Joint) -> Inertia:
    """Link i's inertia moved from link frame i to joint frame J_i (once, numerically)."""
    b = joint.body
    inertia = Inertia(b.mass, list(b.first_moment), [list(r) for r in b.inertia])
    return inertia if joint.after.is_identity else inertia_through(joint.after, inertia)


def grouped_bodies(bodies: list[Inertia], links: list[JointLink]) -> tuple[list[Inertia], Inertia]:
    """Each body (in its joint frame) with its joint-invariant part moved to the parent, tip
    to base; what reaches the base (link 1's part, in the base frame) is returned apart: a
    fixed base drops it, a floating base must add it to its own body.  Zero mass, h_z and
    I_yy per link make every recursion cheaper (parents are dense anyway).  M(q) and the
    potential are unchanged, hence so are C (its Christoffel symbols come from M alone) and
    G; the Pinocchio tests check all four.  Behind a prismatic joint the link never turns
    relative to its parent, so its whole rotational inertia moves (Khalil's rule for
    prismatic joints: XX..ZZ to the parent; with zero mass and first moment it is the same
    about every point); m and h stay.  Only the links' constant transforms P are read."""
    grouped, carried = [None] * len(bodies), None
    for i in reversed(range(len(bodies))):
        body = bodies[i] if carried is None else plain_sum(bodies[i], carried)
        split = split_rotational if links[i].prismatic else split_axisymmetric
        grouped[i], moved = split(body)
        carried = inertia_through(links[i].P, moved)
    return grouped, carried


# ---- the model ----------------------------------------------------------------------------

class Dynamics:
    """Symbolic dynamics of one chain at symbolic joint values q (all functions share one
    graph, hence their intermediates)."""

    def __init__(self, graph: Graph, chain: Chain, q):
        self.g, self.chain, self.n = graph, chain, chain.dof
        trig = joint_trig(graph, chain, q)
        # J_{i-1} -> J_i before the rotation: link i-1's `after`, then joint i's `before`
        afters = [None] + [j.after for j in chain.joints[:-1]]
        self.links = [_joint_link(joint.before if after is None else compose(after, joint.before),
                                  joint, qi, sc)
                      for joint, after, qi, sc in zip(chain.joints, afters, q, trig)]
        self.double_angle = [None if sc is None else (graph.let(1 - 2 * sc[0] * sc[0]), graph.let(2 * sc[0] * sc[1]))
                             for sc in trig]
        self.bodies = [body_in_joint_frame(joint) for joint in chain.joints]
        self._composites = None
        self.grouped, self.base_part = grouped_bodies(self.bodies, self.links)

    # elementary moves between joint frames, each result bound in the graph
    def to_child(self, i, w, v):
        L = self.links[i]
        w, v = motion_through(L.P, w, v)
        if L.prismatic:     # Tz(d): the origin moves by d z
            return self.g.vec(w), self.g.vec(add(v, cross(w, [0, 0, L.d])))
        return self.g.vec(rotz_T(L.c, L.s, w)), self.g.vec(rotz_T(L.c, L.s, v))

    def to_parent(self, i, n, f):
        L = self.links[i]
        if L.prismatic:
            n, f = self.g.vec(add(n, cross([0, 0, L.d], f))), self.g.vec(f)
        else:
            n, f = self.g.vec(rotz(L.c, L.s, n)), self.g.vec(rotz(L.c, L.s, f))
        n, f = force_through(L.P, n, f)
        return self.g.vec(n), self.g.vec(f)

    def inertia_to_parent(self, i, I: Inertia) -> Inertia:
        L = self.links[i]
        if L.prismatic:
            I = inertia_through(translation_z(L.d), I)
            I = Inertia(I.mass, self.g.vec(I.h), self.g.mat(I.rot))
        else:
            I = inertia_rotz(self.g, *self.double_angle[i], I, L.c, L.s)
        I = inertia_through(L.P, I)
        return Inertia(I.mass, self.g.vec(I.h), self.g.mat(I.rot))

    def axis(self, i):
        """The motion subspace S_i in J_i: (z, 0) revolute, (0, z) prismatic."""
        return PRISMATIC_AXIS if self.links[i].prismatic else Z_AXIS

    def _along_axis(self, i, force):
        """S_i^T F for a force (n, f) in J_i: n_z for a revolute joint, f_z for a prismatic one."""
        return force[1][2] if self.links[i].prismatic else force[0][2]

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

    def to_base(self, i, force):
        """A force (n, f) in J_i moved to the base frame (through joints i, ..., 1)."""
        n, f = force
        for j in reversed(range(i + 1)):
            n, f = self.to_parent(j, n, f)
        return n, f

    def mass_matrix(self):
        M = [[0] * self.n for _ in range(self.n)]
        for i, Ic in enumerate(self.composites()):
            F = tuple(self.g.vec(x) for x in apply_inertia(Ic, *self.axis(i)))
            M[i][i] = self.g.let(self._along_axis(i, F))
            for j, Fj in self._up_the_chain(i, F):
                M[i][j] = M[j][i] = self.g.let(self._along_axis(j, Fj))
        return M

    def gravity_torque(self, gravity=None):
        """G_j = z . (h^C_j x a_j) (revolute) or m^C_j z . a_j (prismatic) with a_j = -g in J_j:
        the gradient of the potential energy.  gravity: in the base frame (default the
        chain's; a floating base passes its R^T g)."""
        G, g_frame = [], list(self.chain.gravity if gravity is None else gravity)
        for j, Ic in enumerate(self.composites()):
            L = self.links[j]
            g_frame = matTvec(L.P.R, g_frame)
            g_frame = self.g.vec(g_frame if L.prismatic else rotz_T(L.c, L.s, g_frame))
            a = [-x for x in g_frame]
            G.append(self.g.let(Ic.mass * a[2] if L.prismatic else cross(Ic.h, a)[2]))
        return G

    def friction_torque(self, dq):
        return [self.g.let(l.viscous * dqi + l.coulomb * sp.sign(dqi))
                for l, dqi in zip(self.chain.joints, dq)]

    def velocities(self, dq, root=None):
        """Joint-frame spatial velocities v_i and the axis rates dS_i = v_i x S_i; root: the
        base frame's own velocity (w, v) (a floating base), else at rest."""
        w, v = ([0, 0, 0], [0, 0, 0]) if root is None else root
        vel, dS = [], []
        for i in range(self.n):
            w, v = self.to_child(i, w, v)
            if self.links[i].prismatic:     # S = (0, z): v x S = (0, w x z)
                v = self.g.vec(add(v, [0, 0, dq[i]]))
                dS.append(([0, 0, 0], [w[1], -w[0], 0]))
            else:                           # S = (z, 0): v x S = (w x z, v x z)
                w = self.g.vec(add(w, [0, 0, dq[i]]))
                dS.append(([w[1], -w[0], 0], [v[1], -v[0], 0]))
            vel.append((w, v))
        return vel, dS

    def rnea(self, dq, ddq, gravity=True):
        """tau = M ddq + C dq (+ G): recursive Newton-Euler in the classical form (Luh, Walker
        & Paul 1980), gravity as a base acceleration.  It carries w, dw and the acceleration a
        of each frame origin, not the linear velocity, which the torques never need."""
        a = [-x for x in self.chain.gravity] if gravity else [0, 0, 0]
        return self.newton_euler(dq, ddq, ([0, 0, 0], [0, 0, 0], a))[0]

    def newton_euler(self, dq, ddq, root):
        """RNEA from a given motion of the base frame, root = (w, dw, a) in base axes (a: the
        classical acceleration of its origin, minus gravity); returns the joint torques and
        the force (n, f) that link 1 needs, in J_1 (to_parent(0, ...) moves it to the base:
        left to the caller, so that a fixed base never builds it)."""
        g = self.g
        w, dw, a = root
        forces = []
        for i in range(self.n):
            w, dw, a = self._accelerate(i, w, dw, a, dq[i], ddq[i])
            forces.append(self.body_force(self.grouped[i], w, dw, a))
        tau = [0] * self.n
        for i in reversed(range(self.n)):
            n, f = forces[i]
            tau[i] = g.let(self._along_axis(i, (n, f)))
            if i > 0:
                pn, pf = self.to_parent(i, n, f)
                forces[i - 1] = (g.vec(add(forces[i - 1][0], pn)), g.vec(add(forces[i - 1][1], pf)))
        return tau, forces[0]

    def frame_accelerations(self, dq, ddq) -> list[tuple]:
        """(w, dw, a) of every joint frame on a fixed base, gravity as a base acceleration:
        the RNEA's forward pass alone (the regressor applies unit bodies to it)."""
        w, dw, a = [0, 0, 0], [0, 0, 0], [-x for x in self.chain.gravity]
        frames = []
        for i in range(self.n):
            w, dw, a = self._accelerate(i, w, dw, a, dq[i], ddq[i])
            frames.append((w, dw, a))
        return frames

    def torques_of_force(self, i, force) -> dict:
        """{j: torque of joint j} for a force (n, f) acting on link i (in J_i), j = i, ..., 0."""
        torques = {i: self.g.let(self._along_axis(i, force))}
        for j, F in self._up_the_chain(i, force):
            torques[j] = self.g.let(self._along_axis(j, F))
        return torques

    def _accelerate(self, i, w, dw, a, dqi, ddqi):
        """w, dw and origin acceleration a of J_i from those of J_{i-1}:
        a_i = R^T (a + W p), dw_i = R^T dw + z ddq_i + w_i x z dq_i (R = P.R Rz)."""
        g, L = self.g, self.links[i]
        a = matTvec(L.P.R, add(a, matvec(self._tangential(w, dw), L.P.p)))
        w, dw = matTvec(L.P.R, w), matTvec(L.P.R, dw)
        if L.prismatic:
            return self._slide(L, w, dw, a, dqi, ddqi)
        a = g.vec(rotz_T(L.c, L.s, a))
        w = g.vec(add(rotz_T(L.c, L.s, w), [0, 0, dqi]))
        dw = g.vec(add(rotz_T(L.c, L.s, dw), [w[1] * dqi, -w[0] * dqi, ddqi]))
        return w, dw, a

    def _slide(self, L, w, dw, a, dqi, ddqi):
        """Through Tz(d) of a prismatic joint: w and dw unchanged, the origin acceleration
        a_i = a + W d z + 2 w x z dq_i + z ddq_i (W of J_i, shared with the body force)."""
        g = self.g
        w, dw = g.vec(w), g.vec(dw)
        W = self._tangential(w, dw)
        a = add(a, [W[r][2] * L.d for r in range(3)])
        a = g.vec(add(a, [2 * w[1] * dqi, -2 * w[0] * dqi, ddqi]))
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

    def body_force(self, I: Inertia, w, dw, a):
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
        return self.coriolis_parts(dq)[0]

    def coriolis_parts(self, dq, root=None):
        """C of the joints and, for a floating base moving at root = (w, v) (base axes), what
        its rows and columns need: per joint j the forces (F1, F2, F3) of the algorithm moved
        to the base frame, and the chain's composite B there (None, None for a fixed base)."""
        g, n = self.g, self.n
        vel, dS = self.velocities(dq, root)
        B = [self.body_b(self.grouped[i], *vel[i]) for i in range(n)]
        for i in reversed(range(1, n)):                 # composite B^C, tip to base
            B[i - 1] = self.b_sum(B[i - 1], self._b_to_parent(i, B[i]))
        C = [[0] * n for _ in range(n)]
        at_base = []
        for j, Ic in enumerate(self.composites()):
            isd = apply_inertia(Ic, *dS[j])
            # F1 = I^C dS + B^C S, F2 = I^C S, F3 = B^C^T S
            F1 = tuple(g.vec(x) for x in add_force(isd, self._b_times_axis(j, B[j])))
            F2 = tuple(g.vec(x) for x in apply_inertia(Ic, *self.axis(j)))
            F3 = self._b_transposed_times_axis(j, B[j])
            C[j][j] = g.let(self._along_axis(j, F1))
            ups = zip(self._up_the_chain(j, F1), self._up_the_chain(j, F2), self._up_the_chain(j, F3))
            F1i, F2i, F3i = F1, F2, F3
            for (i, F1i), (_, F2i), (_, F3i) in ups:
                C[i][j] = g.let(self._along_axis(i, F1i))
                C[j][i] = g.let(motion_dot_force(*dS[i], *F2i) + self._along_axis(i, F3i))
            if root is not None:
                at_base.append(tuple(self.to_parent(0, *F) for F in (F1i, F2i, F3i)))
        if root is None:
            return C, None, None
        return C, at_base, self._b_to_parent(0, B[0])

    def _b_times_axis(self, j, B):
        """B S for B = [[B11, 0], [-f x, 0]]: (B11 z, -f x z) revolute, 0 prismatic."""
        B11, mom = B
        if self.links[j].prismatic:
            return [0, 0, 0], [0, 0, 0]
        return [B11[0][2], B11[1][2], B11[2][2]], [-mom[1], mom[0], 0]

    def _b_transposed_times_axis(self, j, B):
        """B^T S = ([B11^T, f x], 0) S: (row z of B11, 0) revolute, (f x z, 0) prismatic."""
        B11, mom = B
        if self.links[j].prismatic:
            return [mom[1], -mom[0], 0], [0, 0, 0]
        return list(B11[2]), [0, 0, 0]

    def body_b(self, I: Inertia, w, v):
        """B11 = 1/2 (w x I - I w x - (I w + h x v) x - (v h^T + h v^T - 2 v.h 1)) and f."""
        g = self.g
        nvec = g.vec(add(matvec(I.rot, w), cross(I.h, v)))
        mom = g.vec(sub(scale(I.mass, v), cross(I.h, w)))
        wI = [cross(w, [I.rot[0][j], I.rot[1][j], I.rot[2][j]]) for j in range(3)]  # columns of w x I
        Iw = [cross(w, I.rot[r]) for r in range(3)]      # rows of I w x are -(w x I_row)
        vh = g.let(dot(v, I.h))
        B11 = [[(wI[c][r] + Iw[r][c] - skew(nvec)[r][c]
                 - v[r] * I.h[c] - I.h[r] * v[c] + (2 * vh if r == c else 0)) / 2
                for c in range(3)] for r in range(3)]
        return g.mat(B11), mom

    def _b_to_parent(self, i, B):
        """Through Rz: B11 -> Rz B11 Rz^T, f -> Rz f; through P = (R, p):
        B11' = R B11 R^T - (R f) p^T + (p . R f) 1, f' = R f."""
        g, L = self.g, self.links[i]
        if L.prismatic:     # through Tz(d): R = 1, p = d z
            B11, mom = self._b_through(B[0], B[1], None, [0, 0, L.d])
        else:
            B11, mom = g.mat(rotz_matrix(L.c, L.s, B[0])), g.vec(rotz(L.c, L.s, B[1]))
        return self._b_through(B11, mom, L.P.R, L.P.p)

    def _b_through(self, B11, mom, R, p):
        """B11' = R B11 R^T - (R f) p^T + (p . R f) 1, f' = R f (R None: the identity)."""
        g = self.g
        Rf = mom if R is None else matvec(R, mom)
        RBRt = B11 if R is None else matmul(matmul(R, B11), transpose(R))
        pRf = dot(p, Rf)
        rot = [[RBRt[r][c] - Rf[r] * p[c] + (pRf if r == c else 0) for c in range(3)] for r in range(3)]
        return g.mat(rot), g.vec(Rf)

    def b_sum(self, a, b):
        return (self.g.mat([[a[0][r][c] + b[0][r][c] for c in range(3)] for r in range(3)]),
                self.g.vec(add(a[1], b[1])))

    def forward_dynamics(self, dq, tau):
        """ddq = M^-1 (tau - C dq - G - F), solved by a symbolic LDL^T factorisation with shared
        intermediates (as PyDy: keep M and the forcing separate, never flatten M^-1 F)."""
        bias = self.rnea(dq, [0] * self.n)
        rhs = [self.g.let(t - b - f) for t, b, f in zip(tau, bias, self.friction_torque(dq))]
        return ldlt_solve(self.g, self.mass_matrix(), rhs)


def _joint_link(P: Transform, joint: Joint, qi, trig) -> JointLink:
    if joint.prismatic:
        return JointLink(P, None, None, qi + joint.offset)
    s, c = trig
    return JointLink(P, c, s)


def add_force(a, b):
    return add(a[0], b[0]), add(a[1], b[1])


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
