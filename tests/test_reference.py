"""Checks of the Pinocchio reference (tests/reference.py) and of the test robot files.

The project's derivation is tested against PinocchioReference, so the reference is itself
checked against things that share none of its code:
* a brute-force Lagrangian written here straight from the DH formulas (link transforms
  multiplied out, velocities by complex-step differentiation, Christoffel symbols by
  finite differences of the mass matrix);
* finite differences of its own pose for the Jacobian, and aba against rnea;
* the Robotics Toolbox for Python (its own recursive Newton-Euler code), when installed.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from support.numeric import dh_frames
from support.reference import PinocchioReference, base_transform, random_state
from talon_robotics.derive.input.robot import Friction, load_robot

HERE = Path(__file__).resolve().parent

ROBOT_FILES = sorted((HERE / "robots").glob("*.yaml"))
NAMES = [p.stem for p in ROBOT_FILES]
TOL = 1e-9


def robot_file(name: str):
    return load_robot(HERE / "robots" / f"{name}.yaml")


def assert_close(actual, expected, tol=TOL):
    """Relative to the size of the whole array, so near-zero entries do not blow it up."""
    actual, expected = np.asarray(actual, float), np.asarray(expected, float)
    assert actual.shape == expected.shape
    scale = max(np.max(np.abs(expected)), 1e-12)
    err = np.max(np.abs(actual - expected))
    assert err <= tol * scale, f"error {err:.3g} vs scale {scale:.3g}"


def states(robot, count=3, seed=0):
    rng = np.random.default_rng(seed)
    return [random_state(robot, rng) for _ in range(count)]


# --- A brute-force Lagrangian, independent of Pinocchio ----------------------------------
#
# Everything is plain numpy that also works on complex numbers, so first derivatives come
# from complex steps (exact to round-off: f'(x) = Im f(x + ih) / h for tiny h).

def bodies(robot):
    """(frame index, mass, com, inertia about com): the links, then the payload point mass."""
    out = [(i, j.mass, np.array(j.com), np.array(j.inertia)) for i, j in enumerate(robot.joints)]
    out.append((robot.dof - 1, robot.payload.mass, np.array(robot.payload.com), np.zeros((3, 3))))
    return out


def com_positions(robot, q):
    F = dh_frames(robot, q)
    return [F[i][:3, :3] @ c + F[i][:3, 3] for i, _, c, _ in bodies(robot)]


def potential(robot, q):
    g = np.array(robot.gravity)
    return -sum(m * g @ p for (_, m, _, _), p in zip(bodies(robot), com_positions(robot, q)))


def complex_step(f, q, direction, h=1e-30):
    return np.imag(f(q + 1j * h * direction)) / h


def body_velocities(robot, q, dq):
    """Linear COM velocity and angular velocity (base axes) of each body, by complex step."""
    F0 = dh_frames(robot, q)
    v = complex_step(lambda x: np.array(com_positions(robot, x)), q, dq)
    Rdot = complex_step(lambda x: np.array([T[:3, :3] for T in dh_frames(robot, x)]), q, dq)
    w = []
    for i, *_ in bodies(robot):
        W = Rdot[i] @ F0[i][:3, :3].real.T          # skew(w) = Rdot R^T
        w.append(np.array([W[2, 1], W[0, 2], W[1, 0]]))
    return v, w


def brute_kinetic(robot, q, dq):
    F0 = dh_frames(robot, q)
    v, w = body_velocities(robot, q, dq)
    T = 0.0
    for (i, m, _, I), vi, wi in zip(bodies(robot), v, w):
        R = F0[i][:3, :3].real
        T += 0.5 * m * vi @ vi + 0.5 * wi @ (R @ I @ R.T) @ wi
    return T


def brute_mass_matrix(robot, q):
    # T(q, dq) = dq^T M dq / 2 is quadratic in dq: polarise it on unit vectors.
    n, E = robot.dof, np.eye(robot.dof)
    M = np.zeros((n, n))
    for a in range(n):
        M[a, a] = 2 * brute_kinetic(robot, q, E[a])
    for a in range(n):
        for b in range(a + 1, n):
            M[a, b] = M[b, a] = brute_kinetic(robot, q, E[a] + E[b]) - (M[a, a] + M[b, b]) / 2
    return M


def brute_mass_matrix_derivatives(robot, q, h=1e-3):
    """dM[k] = dM/dq_k by 4th-order central differences (error ~h^4 + eps/h ~ 1e-13)."""
    E = np.eye(robot.dof)
    f = lambda x: brute_mass_matrix(robot, x)
    return np.array([(-f(q + 2 * h * e) + 8 * f(q + h * e) - 8 * f(q - h * e) + f(q - 2 * h * e))
                     / (12 * h) for e in E])


def christoffel_coriolis(dM, dq):
    """C_kj = sum_i c_ijk dq_i, c_ijk = (dM_kj/dq_i + dM_ki/dq_j - dM_ij/dq_k) / 2."""
    # dM[i, k, j] = dM_kj / dq_i
    return 0.5 * (np.einsum("ikj,i->kj", dM, dq) + np.einsum("jki,i->kj", dM, dq)
                  - np.einsum("kij,i->kj", dM, dq))


# --- The robot files ---------------------------------------------------------------------

def test_robot_set_covers_the_brief():
    got = {(r.dof, r.dh) for r in map(robot_file, NAMES)}
    assert {(3, "standard"), (3, "modified"), (6, "standard"), (6, "modified"),
            (7, "standard"), (7, "modified")} <= got
    assert {"puma560", "ur5", "panda", "chain3_standard", "chain3_modified",
            "chain6_modified", "chain7_standard"} <= set(NAMES)
    robots = list(map(robot_file, NAMES))
    assert sum(np.any(r.base.rpy) for r in robots) >= 2
    assert sum(r.payload.mass > 0 for r in robots) >= 2


@pytest.mark.parametrize("name", NAMES)
def test_robot_file_loads(name):
    r = robot_file(name)
    assert r.name == name
    assert all(j.friction.viscous > 0 for j in r.joints)


# --- Brute-force Lagrangian ----------------------------------------------------------------

@pytest.mark.parametrize("name", NAMES)
def test_against_brute_force_lagrangian(name):
    robot = robot_file(name)
    ref = PinocchioReference(robot)
    for q, dq, ddq, _ in states(robot, count=2):
        M = brute_mass_matrix(robot, q)
        G = np.array([complex_step(lambda x: potential(robot, x), q, e)   # G = dV/dq
                      for e in np.eye(robot.dof)])
        C = christoffel_coriolis(brute_mass_matrix_derivatives(robot, q), dq)
        F = np.array([j.friction.viscous * v + j.friction.coulomb * np.sign(v)
                      for j, v in zip(robot.joints, dq)])
        assert_close(ref.mass_matrix(q), M)
        assert_close(ref.gravity_torque(q), G)
        assert_close(ref.coriolis_matrix(q, dq), C)
        assert_close(ref.coriolis_times_dq(q, dq), C @ dq)
        assert_close(ref.inverse_dynamics(q, dq, ddq), M @ ddq + C @ dq + G + F)
        assert_close(ref.kinetic_energy(q, dq), brute_kinetic(robot, q, dq))
        assert_close(ref.potential_energy(q), potential(robot, q).real)


@pytest.mark.parametrize("name", NAMES)
def test_pose_matches_dh_product_in_world_frame(name):
    robot = robot_file(name)
    ref = PinocchioReference(robot)
    for q, *_ in states(robot):
        assert_close(ref.end_effector_pose(q), base_transform(robot) @ dh_frames(robot, q)[-1].real)


@pytest.mark.parametrize("name", NAMES)
def test_jacobian_is_the_derivative_of_the_pose(name):
    robot = robot_file(name)
    ref = PinocchioReference(robot)
    h = 1e-3
    for q, dq, *_ in states(robot):
        P = lambda t: ref.end_effector_pose(q + t * dq)
        Tdot = (-P(2 * h) + 8 * P(h) - 8 * P(-h) + P(-2 * h)) / (12 * h)
        W = Tdot[:3, :3] @ P(0)[:3, :3].T           # skew(w) = Rdot R^T, world axes
        twist = np.concatenate([Tdot[:3, 3], [W[2, 1], W[0, 2], W[1, 0]]])
        assert_close(ref.jacobian(q) @ dq, twist, tol=1e-8)


# --- Internal consistency --------------------------------------------------------------------

@pytest.mark.parametrize("name", NAMES)
def test_forward_and_inverse_dynamics_invert_each_other(name):
    robot = robot_file(name)
    ref = PinocchioReference(robot)
    for q, dq, ddq, tau in states(robot):
        assert_close(ref.forward_dynamics(q, dq, ref.inverse_dynamics(q, dq, ddq)), ddq)
        assert_close(ref.inverse_dynamics(q, dq, ref.forward_dynamics(q, dq, tau)), tau)
        M = ref.mass_matrix(q)
        assert_close(M, M.T, tol=0)
        assert np.all(np.linalg.eigvalsh(M) > 0)
        assert_close(ref.coriolis_matrix(q, dq) @ dq, ref.coriolis_times_dq(q, dq))
        assert_close(ref.kinetic_energy(q, dq), 0.5 * dq @ M @ dq)


def test_friction_model():
    robot = robot_file("chain3_standard")
    ref = PinocchioReference(robot)
    v, c = ref.viscous, ref.coulomb
    assert_close(ref.friction_torque(np.zeros(3)), np.zeros(3), tol=0)       # sign(0) = 0
    dq = np.array([0.5, -2.0, 0.0])
    assert_close(ref.friction_torque(dq), v * dq + c * np.array([1, -1, 0]), tol=1e-15)


@pytest.mark.parametrize("name", NAMES)
def test_random_state_respects_limits(name):
    robot = robot_file(name)
    for q, dq, ddq, tau in states(robot, count=20):
        for j, qi, vi, ti in zip(robot.joints, q, dq, tau):
            lo, hi = j.limits.q
            assert max(lo, -7.0) <= qi <= min(hi, 7.0)
            assert abs(vi) <= min(1.0, j.limits.dq) and abs(ti) <= min(1.0, j.limits.torque)
        assert ddq.shape == (robot.dof,) and np.all(np.abs(ddq) <= 1)


# --- Cross-check with the Robotics Toolbox for Python ---------------------------------------

def rtb_model(robot):
    """The robot as an RTB DHRobot: Jm = 0, G = 1, symmetric Coulomb friction, payload
    folded into the last link by the parallel-axis theorem, no base (RTB takes gravity in
    the world frame once a base is set, this model takes it in the base frame)."""
    rtb = pytest.importorskip("roboticstoolbox")
    links, n = [], robot.dof
    for i, j in enumerate(robot.joints):
        m, r, I = j.mass, np.array(j.com), np.array(j.inertia)
        if i == n - 1 and robot.payload.mass > 0:
            mp, p = robot.payload.mass, np.array(robot.payload.com)
            c = (m * r + mp * p) / (m + mp)
            shift = lambda mass, d: mass * (d @ d * np.eye(3) - np.outer(d, d))
            I = I + shift(m, r - c) + shift(mp, p - c)
            m, r = m + mp, c
        cls = rtb.RevoluteDH if robot.dh == "standard" else rtb.RevoluteMDH
        links.append(cls(a=j.a, alpha=j.alpha, d=j.d, offset=j.offset, m=m, r=r, I=I, Jm=0.0,
                         G=1.0, B=j.friction.viscous,
                         Tc=[j.friction.coulomb, -j.friction.coulomb]))
    return rtb.DHRobot(links, name=robot.name, gravity=np.array(robot.gravity))


@pytest.mark.parametrize("name", NAMES)
def test_against_rtb_every_robot_file(name):
    robot = robot_file(name)
    ref, model = PinocchioReference(robot), rtb_model(robot)
    T_base = base_transform(robot)
    for q, dq, ddq, _ in states(robot):
        assert_close(ref.inverse_dynamics(q, dq, ddq), model.rne(q, dq, ddq))   # friction too
        assert_close(ref.mass_matrix(q), model.inertia(q))
        assert_close(ref.gravity_torque(q), model.gravload(q))
        assert_close(ref.coriolis_matrix(q, dq), model.coriolis(q, dq))
        assert_close(ref.end_effector_pose(q), T_base @ model.fkine(q).A)
        R = T_base[:3, :3]
        J0 = model.jacob0(q)
        assert_close(ref.jacobian(q), np.vstack([R @ J0[:3], R @ J0[3:]]))


@pytest.fixture(scope="module")
def rtb_puma():
    """RTB's own Puma 560, reduced to what puma560.yaml models: Jm = 0 and link 3's Ixx as
    in the file (RTB's value is not a realisable inertia; see the file's header)."""
    rtb = pytest.importorskip("roboticstoolbox")
    puma = rtb.models.DH.Puma560()
    ours = robot_file("puma560")
    for link in puma.links:
        link.Jm = 0.0
    puma.links[2].I = np.array(ours.joints[2].inertia)
    return puma, ours


def test_puma560_file_is_rtb_puma560(rtb_puma):
    puma, ours = rtb_puma
    for k, (link, j) in enumerate(zip(puma.links, ours.joints)):
        assert (j.a, j.alpha, j.d, j.offset, j.mass) == pytest.approx(
            (link.a, link.alpha, link.d, link.offset, link.m), rel=1e-12, abs=1e-15)
        assert j.com == pytest.approx(tuple(link.r), abs=1e-15)
        assert j.limits.q == pytest.approx(tuple(link.qlim), rel=1e-12)
        if k != 0:          # link 1: only Iyy enters the dynamics, see the file's header
            assert_close(j.inertia, link.I, tol=1e-15)
        G, B, (tp, tm) = abs(link.G), link.B, link.Tc
        assert j.friction.viscous == pytest.approx(B * G**2, rel=1e-12)
        assert j.friction.coulomb == pytest.approx(G * (abs(tp) + abs(tm)) / 2, rel=1e-12)
    assert ours.joints[0].inertia[1][1] == puma.links[0].I[1, 1]


def test_puma560_against_rtb(rtb_puma):
    puma, ours = rtb_puma
    nofric = puma.nofriction(coulomb=True, viscous=True)
    viscous_only = puma.nofriction(coulomb=True, viscous=False)
    ref = PinocchioReference(ours)
    # Our robot with only its viscous friction, to compare with RTB's G^2 B dq.
    ref_viscous = PinocchioReference(dataclasses.replace(ours, joints=tuple(
        dataclasses.replace(j, friction=Friction(viscous=j.friction.viscous))
        for j in ours.joints)))
    for q, dq, ddq, _ in states(ours, count=4):
        rigid = ref.inverse_dynamics(q, dq, ddq) - ref.friction_torque(dq)
        assert_close(rigid, nofric.rne(q, dq, ddq))
        assert_close(ref_viscous.inverse_dynamics(q, dq, ddq), viscous_only.rne(q, dq, ddq))
        assert_close(ref.mass_matrix(q), nofric.inertia(q))
        assert_close(ref.gravity_torque(q), nofric.gravload(q))
        assert_close(ref.coriolis_matrix(q, dq), nofric.coriolis(q, dq))
        assert_close(ref.end_effector_pose(q), nofric.fkine(q).A)
        assert_close(ref.jacobian(q), nofric.jacob0(q))
    for q in (puma.qz, puma.qr, puma.qn):       # RTB's named poses
        assert_close(ref.gravity_torque(q), nofric.gravload(q))


def test_panda_file_is_rtb_panda():
    rtb = pytest.importorskip("roboticstoolbox")
    panda, ours = rtb.models.DH.Panda(), robot_file("panda")
    assert panda.mdh and ours.dh == "modified"
    for link, j in zip(panda.links, ours.joints):
        assert (j.a, j.alpha, j.d, j.offset, j.mass) == pytest.approx(
            (link.a, link.alpha, link.d, link.offset, link.m), rel=1e-12, abs=1e-15)
        assert j.com == pytest.approx(tuple(link.r), abs=1e-15)
        assert j.limits.q == pytest.approx(tuple(link.qlim), rel=1e-12)
        assert_close(j.inertia, link.I, tol=1e-15)


def test_ur5_file_is_rtb_ur5():
    rtb = pytest.importorskip("roboticstoolbox")
    ur5, ours = rtb.models.DH.UR5(), robot_file("ur5")
    for link, j in zip(ur5.links, ours.joints):
        assert (j.a, j.alpha, j.d, j.offset, j.mass) == pytest.approx(
            (link.a, link.alpha, link.d, link.offset, link.m), rel=1e-12, abs=1e-15)
        assert j.com == pytest.approx(tuple(link.r), abs=1e-15)
