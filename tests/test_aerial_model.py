"""The coupled platform + arm model (<name>_aerial_model.*) against Pinocchio with a
free-flyer root (tests/support/aerial_reference.py: the platform's inertia on a
JointModelFreeFlyer and the DH arm of tests/support/reference.py appended at arm_mount), for
the generated Python and the generated C, for the shipped paper_drone_arm and a 6-joint arm
on a hexarotor (tests/robots_aerial/six_joint_drone.yaml: offset com, full inertia, a mount turned
about all three axes), at random states: random unit quaternions, positions within 1 m.

Tolerance: the issue asks for 1e-9 relative; both sides are rounding-level computations of
the same quantities (observed below 1e-14 norm-wise, forward dynamics included), so 1e-12
is asserted, which leaves three decades for M's conditioning in the forward dynamics."""
from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from support.aerial_reference import AerialReference
from support.harness import ALL_ROBOT_FILES, ROOT, CModule, Generated, relative_error
from talon_robotics.derive.codegen.render import render_module, write_files
from talon_robotics.derive.input.platform import allocation_matrix
from talon_robotics.derive.input.robot import DEFAULT_ROBOT, load_robot
from talon_robotics.derive.pipeline import Result, aerial_module, derive_aerial
from talon_robotics.runtime.models import import_by_path

PAPER = DEFAULT_ROBOT.with_name("paper_drone_arm.yaml")
SIX = ROOT / "tests" / "robots_aerial" / "six_joint_drone.yaml"
ROBOTS = [PAPER, SIX]
TOL = 1e-12
STATES = 10


def derive_aerial_only(path, folder) -> Generated:
    """The aerial module alone (the fixed-base model and controllers are other tests')."""
    robot = load_robot(path)
    programs = derive_aerial(robot)
    write_files(render_module(aerial_module(robot, programs), robot.source, robot.source_sha256), folder)
    return Generated(robot, Result(robot, [], {}, aerial_programs=programs), folder)


@pytest.fixture(scope="module")
def aerial(tmp_path_factory, generated_robots):
    """Robot file -> (Generated, Python module, C module, Pinocchio reference), once each.
    A shipped robot is conftest's, derived whole once per session (other modules use it)."""
    cache = {}

    def get(path):
        if path not in cache:
            generated = generated_robots(path) if path in ALL_ROBOT_FILES else \
                derive_aerial_only(path, tmp_path_factory.mktemp(f"{path.stem}_aerial"))
            python = import_by_path(generated.folder / f"{generated.name}_aerial_model.py",
                                    f"{generated.name}_aerial_model")
            cache[path] = (generated, python, CModule(generated, "aerial_model"),
                           AerialReference.from_robot(generated.robot))
        return cache[path]
    return get


def states(ref, seed=7, count=STATES):
    rng = np.random.default_rng(seed)
    return [ref.random_state(rng) for _ in range(count)]


def reference_values(ref, q, v, a, tau) -> dict:
    return {"mass_matrix": ref.mass_matrix(q), "nonlinear_effects": ref.nonlinear_effects(q, v),
            "gravity": ref.gravity(q), "inverse_dynamics": ref.inverse_dynamics(q, v, a),
            "forward_dynamics": ref.forward_dynamics(q, v, tau), "total_momentum": ref.total_momentum(q, v),
            "center_of_mass": ref.center_of_mass(q), "end_effector_pose": ref.end_effector_pose(q),
            "jacobian": ref.jacobian(q)}


def generated_values(model, q, v, a, tau) -> dict:
    return {"mass_matrix": model.mass_matrix(q), "nonlinear_effects": model.nonlinear_effects(q, v),
            "gravity": model.gravity(q), "inverse_dynamics": model.inverse_dynamics(q, v, a),
            "forward_dynamics": model.forward_dynamics(q, v, tau), "total_momentum": model.total_momentum(q, v),
            "center_of_mass": model.center_of_mass(q), "end_effector_pose": model.end_effector_pose(q),
            "jacobian": model.jacobian(q)}


@pytest.mark.parametrize("language", ["python", "c"])
@pytest.mark.parametrize("path", ROBOTS, ids=lambda p: p.stem)
def test_every_function_matches_pinocchio_free_flyer(path, language, aerial):
    """crba, nonLinearEffects, computeGeneralizedGravity, rnea (+ friction), aba (on tau -
    friction), computeCentroidalMomentum, centerOfMass, the tip's placement and its
    LOCAL_WORLD_ALIGNED frame Jacobian."""
    _, python, c, ref = aerial(path)
    model = python if language == "python" else c
    worst = {}
    for q, v, a, tau in states(ref):
        got, expected = generated_values(model, q, v, a, tau), reference_values(ref, q, v, a, tau)
        for name in expected:
            worst[name] = max(worst.get(name, 0.0), relative_error(got[name], expected[name]))
    bad = {name: f"{e:.2e}" for name, e in worst.items() if not e <= TOL}
    assert not bad, f"relative errors above {TOL}: {bad}"


def test_the_states_exercise_the_free_flyer(aerial):
    """The random states are not degenerate: the attitude is far from level, the body far
    from the origin, and the mass matrix's root-arm coupling is not zero."""
    _, python, _, ref = aerial(SIX)
    for q, *_ in states(ref, count=3):
        assert np.linalg.norm(q[:3]) > 0.1 and abs(q[6]) < 0.99
        assert np.isclose(np.linalg.norm(q[3:7]), 1.0, rtol=1e-15, atol=0)
        M = python.mass_matrix(q)
        assert np.abs(M[:6, 6:]).max() > 1e-2 and np.abs(M[:3, 3:6]).max() > 1e-2


# ---- the Coriolis matrix -------------------------------------------------------------------

@pytest.mark.parametrize("language", ["python", "c"])
@pytest.mark.parametrize("path", ROBOTS, ids=lambda p: p.stem)
def test_coriolis_times_v_is_nle_minus_gravity(path, language, aerial):
    _, python, c, ref = aerial(path)
    model = python if language == "python" else c
    for q, v, _, _ in states(ref):
        expected = ref.nonlinear_effects(q, v) - ref.gravity(q)
        assert relative_error(model.coriolis_matrix(q, v) @ v, expected) <= TOL


def mass_matrix_rate(ref, q, v, h=1e-3) -> np.ndarray:
    """dM/dt along the motion with velocity v, from Pinocchio's crba on the exact curve
    q(t) = integrate(q, t v) (SE(3) exponential for the root): central differences at h and
    h/2, Richardson-extrapolated.  Truncation O(h^4 |M^(5)|) ~ 1e-12, rounding
    ~ 1e-16 |M| / h ~ 1e-13, both far below the 1e-9 asserted relative to |dM/dt|."""
    def central(step):
        return (ref.mass_matrix(pin.integrate(ref.model, q, step * v))
                - ref.mass_matrix(pin.integrate(ref.model, q, -step * v))) / (2 * step)
    return (4 * central(h / 2) - central(h)) / 3


@pytest.mark.parametrize("path", ROBOTS, ids=lambda p: p.stem)
def test_mass_matrix_rate_minus_twice_coriolis_is_skew(path, aerial):
    _, python, _, ref = aerial(path)
    for q, v, _, _ in states(ref, count=4):
        Mdot = mass_matrix_rate(ref, q, v)
        N = Mdot - 2 * python.coriolis_matrix(q, v)
        assert np.abs(N + N.T).max() <= 1e-9 * np.abs(Mdot).max()
        # not vacuous: M changes along the motion and N is far from zero
        assert np.abs(Mdot).max() > 1e-3 and np.abs(N).max() > 0.1 * np.abs(Mdot).max()


@pytest.mark.parametrize("path", ROBOTS, ids=lambda p: p.stem)
def test_coriolis_matrix_equals_pinocchios(path, aerial):
    """pinocchio.computeCoriolisMatrix with a free-flyer root agrees entry for entry: both
    are the Christoffel-consistent C of Echeandia & Wensing's construction."""
    _, python, _, ref = aerial(path)
    for q, v, _, _ in states(ref):
        assert relative_error(python.coriolis_matrix(q, v), ref.coriolis_matrix(q, v)) <= TOL


# ---- the paper's hovering assumption, at rest ------------------------------------------------

def test_hovering_level_at_rest_gives_the_fixed_base_gravity_torque(aerial, generated_robots):
    """Level (identity quaternion), anywhere, at rest: the arm's joints feel exactly the
    fixed-base model's gravity torque (the mount maps world gravity onto the robot file's),
    and the root holds the whole weight, m_total |g| along body z."""
    _, python, _, ref = aerial(PAPER)
    fixed = generated_robots(PAPER).python()
    rng = np.random.default_rng(3)
    for _ in range(5):
        joints = rng.uniform(-2.5, 2.5, 2)
        q = np.concatenate([rng.uniform(-5, 5, 3), [0, 0, 0, 1], joints])
        G = python.gravity(q)
        assert relative_error(G[6:], fixed.gravity_torque(joints)) <= 1e-14
        np.testing.assert_allclose(G[:3], [0, 0, ref.total_mass * 9.8], rtol=1e-14, atol=1e-12)


# ---- rotor allocation ------------------------------------------------------------------

@pytest.mark.parametrize("language", ["python", "c"])
@pytest.mark.parametrize("path", ROBOTS, ids=lambda p: p.stem)
def test_allocation_matrix_is_the_platforms(path, language, aerial):
    generated, python, c, _ = aerial(path)
    model = python if language == "python" else c
    np.testing.assert_array_equal(model.allocation_matrix(), allocation_matrix(generated.robot.platform.rotors))


def expected_thrusts(rotors, wrench):
    """By hand: the least-norm thrusts for [f_z, n_x, n_y, n_z], then each clipped."""
    A4 = allocation_matrix(rotors)[2:]
    raw = np.linalg.pinv(A4) @ np.asarray(wrench)[2:]
    return np.clip(raw, 0.0, [r.max_thrust for r in rotors]), raw


@pytest.mark.parametrize("language", ["python", "c"])
@pytest.mark.parametrize("path", ROBOTS, ids=lambda p: p.stem)
def test_allocation_inverse_is_the_saturated_pseudo_inverse(path, language, aerial):
    generated, python, c, _ = aerial(path)
    model = python if language == "python" else c
    rotors = generated.robot.platform.rotors
    A = allocation_matrix(rotors)
    rng = np.random.default_rng(11)
    weight = 9.8 * AerialReference.from_robot(generated.robot).total_mass
    inside = clipped = 0
    for k in range(200):
        size = 1.0 if k % 2 else 20.0         # well inside, or past, what the rotors can give
        torque = rng.uniform(-1, 1, 3) * np.array([0.01, 0.01, 0.001]) * weight * size
        thrust = rng.uniform(0.8, 1.2 if k % 2 else 3.0) * weight
        wrench = np.concatenate([rng.uniform(-5, 5, 2), [thrust], torque])
        thrusts = model.allocation_inverse(wrench)
        expected, raw = expected_thrusts(rotors, wrench)
        np.testing.assert_allclose(thrusts, expected, rtol=1e-12, atol=1e-12 * weight)
        if np.array_equal(expected, raw):     # nothing saturated: the wrench is made exactly
            inside += 1
            np.testing.assert_allclose((A @ thrusts)[2:], wrench[2:], rtol=1e-12, atol=1e-12 * weight)
        else:
            clipped += 1
    assert inside > 20 and clipped > 20      # both branches were exercised


def test_allocation_inverse_saturation_by_hand(aerial):
    """The paper's X quadrotor, hover thrust split evenly; a yaw demand past what the rotors
    can give drives two of them to zero and two to the maximum."""
    _, python, _, _ = aerial(PAPER)
    np.testing.assert_allclose(python.allocation_inverse([3.0, -2.0, 18.0, 0, 0, 0]), [4.5] * 4, rtol=1e-15)
    np.testing.assert_array_equal(python.allocation_inverse([0, 0, 100.0, 0, 0, 0]), [10.0] * 4)
    np.testing.assert_array_equal(python.allocation_inverse([0, 0, -5.0, 0, 0, 0]), [0.0] * 4)
    # rotor i's yaw torque is drag_i T_i, drag = -direction 0.016 m: for n_z = 1 N m the least-
    # norm split is 4.5 + drag_i / (4 0.016^2) = 4.5 -+ 15.625 (counter-clockwise rotors 0
    # and 2 lose thrust), clipped to 0 and 10
    np.testing.assert_array_equal(python.allocation_inverse([0, 0, 18.0, 0, 0, 1.0]), [0.0, 10.0, 0.0, 10.0])


# ---- CasADi -------------------------------------------------------------------------------

@pytest.mark.parametrize("path", ROBOTS, ids=lambda p: p.stem)
def test_casadi_functions_and_jacobians(path, aerial):
    """The .casadi file's functions are the generated Python's, and its forward-dynamics
    Jacobian in tau is M^-1 (Pinocchio's computeMinverse); no linearisation (dq/dt is not v)."""
    from talon_robotics.derive.codegen.casadi import load
    generated, python, _, ref = aerial(path)
    functions = load(generated.folder / f"{generated.name}_aerial_model.casadi")
    assert "linearization" not in functions
    for q, v, a, tau in states(ref, count=3):
        assert relative_error(np.array(functions["mass_matrix"](q)), python.mass_matrix(q)) <= TOL
        fd = np.array(functions["forward_dynamics"](q, v, tau)).ravel()
        assert relative_error(fd, python.forward_dynamics(q, v, tau)) <= TOL
        _, _, d_tau = functions["forward_dynamics_jacobians"](q, v, tau)
        Minv = pin.computeMinverse(ref.model, ref.data, q)
        # an inverse: both sides' rounding grows with cond(M) (up to 1e5 here)
        assert relative_error(np.array(d_tau), np.triu(Minv) + np.triu(Minv, 1).T) <= 1e-10
        _, _, d_a = functions["inverse_dynamics_jacobians"](q, v, a)
        assert relative_error(np.array(d_a), python.mass_matrix(q)) <= TOL
