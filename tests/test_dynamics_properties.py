"""Structural properties of the generated dynamics that any correct model has, for every robot:
M symmetric positive definite; dM/dt - 2C skew; C the Christoffel form of M; inverse and
forward dynamics inverse to each other; friction as documented; and, for small arms, energy
conserved along a frictionless free motion.  Derivatives of M come exactly (to round-off)
from the CasADi functions, by automatic differentiation, not by finite differences."""
import dataclasses

import casadi as ca
import numpy as np
import pytest
from conftest import ROBOT_PARAMS
from support.harness import ROOT, generate, relative_error
from support.numeric import dh_transform, rk4_step
from talon_robotics.derive.codegen import casadi as casadi_model
from talon_robotics.derive.input.robot import Friction, load_robot

STATES = 10


def states(n, count=STATES, seed=3):
    """Random (q, dq): any q is a valid configuration; dq of order 1 rad/s."""
    rng = np.random.default_rng(seed)
    return [(rng.uniform(-np.pi, np.pi, n), rng.uniform(-1.5, 1.5, n)) for _ in range(count)]


def mass_matrix_derivatives(generated):
    """Functions q -> [dM/dq_k for each k] and (q, dq) -> dM/dt, differentiated by CasADi on
    the SX graph of the generated mass_matrix."""
    M_of = casadi_model.load(generated.path(".casadi"))["mass_matrix"]
    n = generated.robot.dof
    q, dq = ca.SX.sym("q", n), ca.SX.sym("dq", n)
    M = ca.vec(M_of(q))                                   # column-major, as ca.reshape expects
    J = ca.jacobian(M, q)
    partials = ca.Function("dM_dq", [q], [ca.reshape(J[:, k], n, n) for k in range(n)])
    M_dot = ca.Function("dM_dt", [q, dq], [ca.reshape(ca.jtimes(M, q, dq), n, n)])
    return (lambda x: np.array([d.full() for d in partials(x)]),   # [k, i, j] = dM_ij/dq_k
            lambda x, v: M_dot(x, v).full())


@pytest.fixture(params=ROBOT_PARAMS["argvalues"], ids=ROBOT_PARAMS["ids"])
def robot(request, generated_robots):
    generated = generated_robots(request.param)
    return generated, generated.python()


def test_mass_matrix_is_symmetric_positive_definite(robot):
    generated, model = robot
    for q, _ in states(generated.robot.dof):
        M = model.mass_matrix(q)
        assert np.array_equal(M, M.T), "M must be symmetric entry by entry (it is written so)"
        np.linalg.cholesky(M)                                   # raises if not positive definite
        assert np.linalg.eigvalsh(M).min() > 0


def test_mass_matrix_derivative_minus_twice_coriolis_is_skew(robot):
    """x^T (dM/dt - 2C) x = 0: the passivity property controllers rely on."""
    generated, model = robot
    _, M_dot = mass_matrix_derivatives(generated)
    for q, dq in states(generated.robot.dof):
        Md, C = M_dot(q, dq), model.coriolis_matrix(q, dq)
        N = Md - 2 * C
        scale = max(np.abs(Md).max(), 2 * np.abs(C).max())
        assert np.abs(N + N.T).max() <= 1e-10 * scale, f"N + N^T = {N + N.T}"


def test_coriolis_is_the_christoffel_form(robot):
    """C is linear in dq, and its coefficients Gamma_ijk = C_ij(q, e_k) are the Christoffel
    symbols of M: symmetric in j, k and equal to 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i).
    (The skew test alone does not pin C down: C^T, or C plus any skew matrix, passes it.)"""
    generated, model = robot
    n = generated.robot.dof
    partials, _ = mass_matrix_derivatives(generated)
    basis = np.eye(n)
    for (q, dq), (_, other) in zip(states(n), states(n, seed=4)):
        combined = model.coriolis_matrix(q, 0.7 * dq - 1.3 * other)
        separate = 0.7 * model.coriolis_matrix(q, dq) - 1.3 * model.coriolis_matrix(q, other)
        assert relative_error(combined, separate) <= 1e-10, "C is not linear in dq"
        gamma = np.stack([model.coriolis_matrix(q, basis[k]) for k in range(n)], axis=-1)
        assert relative_error(gamma, gamma.transpose(0, 2, 1)) <= 1e-10, "Gamma_ijk != Gamma_ikj"
        dM = np.einsum("kij->ijk", partials(q))                  # dM[i, j, k] = dM_ij/dq_k
        christoffel = (dM + np.einsum("ikj->ijk", dM) - np.einsum("jki->ijk", dM)) / 2
        assert relative_error(gamma, christoffel) <= 1e-10


def test_inverse_and_forward_dynamics_invert_each_other(robot):
    generated, model = robot
    rng = np.random.default_rng(5)
    for q, dq in states(generated.robot.dof):
        ddq, tau = rng.uniform(-2, 2, (2, len(q)))
        round_trip = model.forward_dynamics(q, dq, model.inverse_dynamics(q, dq, ddq))
        assert relative_error(round_trip, ddq) <= 1e-9, "FD(ID(ddq)) != ddq"
        round_trip = model.inverse_dynamics(q, dq, model.forward_dynamics(q, dq, tau))
        assert relative_error(round_trip, tau) <= 1e-9, "ID(FD(tau)) != tau"


def test_friction_is_viscous_plus_coulomb_with_sign_of_zero_zero(robot):
    generated, model = robot
    joints = generated.robot.joints
    viscous = np.array([j.friction.viscous for j in joints])
    coulomb = np.array([j.friction.coulomb for j in joints])
    n = len(joints)
    # Every joint at rest in turn, the others moving either way (a joint at rest must feel
    # no Coulomb torque: sign(0) = 0, not +-1).
    for rest in range(n):
        dq = np.where(np.arange(n) % 2 == 0, 0.8, -1.1)
        dq[rest] = 0.0
        F = model.friction_torque(dq)
        assert F[rest] == 0.0
        assert relative_error(F, viscous * dq + coulomb * np.sign(dq)) <= 1e-14
    assert np.array_equal(model.friction_torque(np.zeros(n)), np.zeros(n))


# ---- energy along a frictionless free motion --------------------------------------------

def potential_energy(robot, q):
    """V = -sum_i m_i g . p_ci in the base frame, the DH frames multiplied out in numpy."""
    g, T, V = np.array(robot.gravity), np.eye(4), 0.0
    for i, (joint, qi) in enumerate(zip(robot.joints, q)):
        T = T @ dh_transform(robot.dh, joint, qi).real
        point_masses = [(joint.mass, joint.com)]
        if i == robot.dof - 1:
            point_masses.append((robot.payload.mass, robot.payload.com))
        for m, com in point_masses:
            V -= m * g @ (T[:3, :3] @ com + T[:3, 3])
    return V


# Small arms only: each needs a derivation of its own (the frictionless copy).
ENERGY_ROBOTS = [ROOT / "derive" / "input" / "robots" / "paper_arm.yaml",
                 ROOT / "tests" / "robots" / "chain3_standard.yaml"]


@pytest.mark.parametrize("path", ENERGY_ROBOTS, ids=[p.stem for p in ENERGY_ROBOTS])
def test_energy_is_conserved_in_frictionless_free_motion(path, tmp_path):
    """tau = 0, no friction, gravity on: T + V is a constant of the motion.  RK4 at h = 1e-4 s
    over 0.5 s (joint rates reach ~8 rad/s): its global error is O(h^4); measured, the drift
    is ~2e-14 of the largest kinetic energy at h = 1e-4 and ~2e-13 at h = 2e-4 (the h^4
    scaling, plus round-off).  A bound of 1e-11 leaves a margin of ~400 over that, while a
    relative error of 1e-8 in the Coriolis torque already drifts by ~1e-10 or more."""
    robot = load_robot(path)
    frictionless = dataclasses.replace(robot, joints=tuple(
        dataclasses.replace(j, friction=Friction()) for j in robot.joints))
    model = generate(frictionless, tmp_path, controllers=()).python()      # the model alone: all it needs
    n = robot.dof
    q0, dq0 = states(n, count=1, seed=11)[0]

    q, dq, trajectory = q0, dq0, [np.concatenate([q0, dq0])]
    for _ in range(5000):
        q, dq = rk4_step(model.forward_dynamics, q, dq, np.zeros(n), 1e-4)
        trajectory.append(np.concatenate([q, dq]))
    kinetic = np.array([x[n:] @ model.mass_matrix(x[:n]) @ x[n:] / 2 for x in trajectory])
    energy = kinetic + np.array([potential_energy(robot, x[:n]) for x in trajectory])
    drift = np.abs(energy - energy[0]).max()
    assert drift <= 1e-11 * kinetic.max(), f"T + V drifted by {drift:.3g}, max T {kinetic.max():.3g}"
