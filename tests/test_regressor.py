"""The base-parameter regressor (docs/identification.md): regressor @ base_parameters is the
generated inverse dynamics, p is the numeric rank of Pinocchio's joint-torque regressor plus
2n, the definitions (generated JSON and header) evaluated on the robot file's standard
parameters give base_parameters(), and a parameter outside the dynamics changes nothing."""
import json
import re
from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest
from support.harness import ALL_ROBOT_FILES, ROOT, CModule, Generated, relative_error
from support.reference import PinocchioReference, random_state
from support.urdf_reference import UrdfReference
from talon_robotics.derive.codegen import casadi as casadi_model
from talon_robotics.derive.codegen.render import write_files
from talon_robotics.derive.input.robot import DEFAULT_ROBOT, load_robot
from talon_robotics.derive.input.urdf import load_urdf
from talon_robotics.derive.pipeline import derive_model, run

PRISMATIC = sorted((ROOT / "tests" / "robots_prismatic").glob("*.yaml"))
DH_ROBOTS = ALL_ROBOT_FILES + PRISMATIC
DRONE_ARM = ROOT / "tests" / "robots" / "drone_arm.urdf"
DRONE_ARM_TIP = "gripper"
# Two double evaluations of the same torque by different sums (RNEA vs regressor columns times
# parameters) differ by rounding only: ~1e-16 relative observed; 1e-12 leaves room for the
# cancellation of large column entries against each other.
TOLERANCE = 1e-12
STATES = 30
# Pinocchio's columns that are zero in exact arithmetic come out as rounding noise (1e-16 of
# the largest); independent columns' singular values stay above 1e-4 of the largest and
# dependent ones below 1e-12 (checked below), so the rank does not hang on the threshold.
NOISE, RANK_GAP_LOW, RANK_GAP_HIGH = 1e-10, 1e-12, 1e-4
COUNTS = {"puma560": 36, "ur5": 36, "panda": 43}     # inertial, before friction (issue 11)


@pytest.fixture(scope="module")
def drone_arm(tmp_path_factory):
    """drone_arm.urdf on a fixed base, its model only (no controllers: a third of the time)."""
    robot, folder = load_urdf(DRONE_ARM, tip=DRONE_ARM_TIP), tmp_path_factory.mktemp("drone_arm_urdf")
    result = run(robot, controllers=())
    write_files(result.files, folder)
    return Generated(robot, result, folder)


def states(robot, count=STATES, seed=5):
    rng = np.random.default_rng(seed)
    return [random_state(robot, rng)[:3] for _ in range(count)]


def assert_regressor_gives_inverse_dynamics(model, robot):
    beta = model.base_parameters()
    worst = 0.0
    for q, dq, ddq in states(robot):
        Y = model.regressor(q, dq, ddq)
        assert Y.shape == (robot.dof, beta.size)
        worst = max(worst, relative_error(Y @ beta, model.inverse_dynamics(q, dq, ddq)))
    assert worst <= TOLERANCE, f"{robot.name}: |Y beta - tau| / |tau| = {worst:.3g}"


@pytest.mark.parametrize("path", DH_ROBOTS, ids=[p.stem for p in DH_ROBOTS])
def test_python_regressor_times_base_parameters_is_inverse_dynamics(path, generated_robots):
    generated = generated_robots(path)
    assert_regressor_gives_inverse_dynamics(generated.python(), generated.robot)


@pytest.mark.parametrize("path", DH_ROBOTS, ids=[p.stem for p in DH_ROBOTS])
def test_c_regressor_times_base_parameters_is_inverse_dynamics(path, generated_robots, c_models):
    assert_regressor_gives_inverse_dynamics(c_models(path), generated_robots(path).robot)


def test_urdf_regressor_times_base_parameters_is_inverse_dynamics(drone_arm):
    assert_regressor_gives_inverse_dynamics(drone_arm.python(), drone_arm.robot)
    assert_regressor_gives_inverse_dynamics(CModule(drone_arm), drone_arm.robot)


def test_friction_columns_come_last(generated_robots):
    """Viscous then Coulomb, one column per joint, also where the coefficient is 0."""
    generated = generated_robots(ROOT / "tests" / "robots" / "puma560.yaml")
    model, n = generated.python(), generated.robot.dof
    q, dq, ddq = states(generated.robot, 1)[0]
    dq[2] = 0.0
    Y = model.regressor(q, dq, ddq)
    np.testing.assert_array_equal(Y[:, -2 * n:-n], np.diag(dq))
    np.testing.assert_array_equal(Y[:, -n:], np.diag(np.sign(dq)))
    beta = model.base_parameters()
    np.testing.assert_array_equal(beta[-2 * n:], [j.friction.viscous for j in generated.robot.joints]
                                  + [j.friction.coulomb for j in generated.robot.joints])
    assert model.BASE_PARAMETER_NAMES[-2 * n:] == [f"FV{i + 1}" for i in range(n)] + [f"FC{i + 1}" for i in range(n)]


# ---- the count against Pinocchio -------------------------------------------------------------

def numeric_rank(W: np.ndarray) -> int:
    """Rank of W with columns scaled to unit norm (noise columns dropped); the singular values
    must show a clear gap around it."""
    norms = np.linalg.norm(W, axis=0)
    W = W[:, norms > NOISE * norms.max()]
    s = np.linalg.svd(W / np.linalg.norm(W, axis=0), compute_uv=False)
    rank = int(np.sum(s > 1e-9 * s[0]))
    assert s[rank - 1] > RANK_GAP_HIGH * s[0], f"smallest kept singular value {s[rank - 1] / s[0]:.2g}"
    assert rank == len(s) or s[rank] < RANK_GAP_LOW * s[0], f"largest dropped {s[rank] / s[0]:.2g}"
    return rank


def pinocchio_stack(model, data, states_, to_q=lambda q: q) -> np.ndarray:
    return np.vstack([pin.computeJointTorqueRegressor(model, data, to_q(q), dq, ddq).copy()
                      for q, dq, ddq in states_])


def assert_count_is_pinocchio_rank(python, robot, pinocchio_W, states_):
    n = robot.dof
    p = python.BASE_PARAMETERS
    ours = np.vstack([python.regressor(*s)[:, :p - 2 * n] for s in states_])
    rank = numeric_rank(pinocchio_W)
    assert p == rank + 2 * n, f"{robot.name}: p = {p}, Pinocchio's rank {rank} + 2n = {rank + 2 * n}"
    assert numeric_rank(ours) == p - 2 * n, "the inertial columns must be independent"
    assert numeric_rank(np.hstack([ours, pinocchio_W])) == rank, "the two must span the same space"


@pytest.mark.parametrize("path", DH_ROBOTS, ids=[p.stem for p in DH_ROBOTS])
def test_count_is_rank_of_pinocchio_regressor_plus_2n(path, generated_robots):
    generated = generated_robots(path)
    robot, python = generated.robot, generated.python()
    ref = PinocchioReference(robot)
    states_ = states(robot)
    assert_count_is_pinocchio_rank(python, robot, pinocchio_stack(ref.model, ref.data, states_), states_)
    if robot.name in COUNTS:
        assert python.BASE_PARAMETERS - 2 * robot.dof == COUNTS[robot.name]


def test_urdf_count_is_rank_of_pinocchio_regressor_plus_2n(drone_arm):
    robot, python = drone_arm.robot, drone_arm.python()
    ref = UrdfReference(DRONE_ARM, None, DRONE_ARM_TIP, robot.gravity)
    states_ = states(robot)
    W = pinocchio_stack(ref.model, ref.data, states_, ref.q)
    assert_count_is_pinocchio_rank(python, robot, W, states_)


# ---- definitions -----------------------------------------------------------------------------

def standard_parameters(robot) -> dict:
    """Per link i: M, MX.. (m c), XX.. (inertia about the origin of DH frame i), from the robot
    file; the payload (a point mass) added to the last link."""
    values = {}
    for i, joint in enumerate(robot.joints, start=1):
        bodies = [(joint.mass, np.asarray(joint.com, float), np.asarray(joint.inertia, float))]
        if i == robot.dof and robot.payload.mass:
            bodies.append((robot.payload.mass, np.asarray(robot.payload.com, float), np.zeros((3, 3))))
        m, h, inertia = 0.0, np.zeros(3), np.zeros((3, 3))
        for mass, c, about_com in bodies:
            m, h = m + mass, h + mass * c
            inertia = inertia + about_com + mass * (c @ c * np.eye(3) - np.outer(c, c))
        entries = {"M": m, "MX": h[0], "MY": h[1], "MZ": h[2], "XX": inertia[0, 0], "XY": inertia[0, 1],
                   "XZ": inertia[0, 2], "YY": inertia[1, 1], "YZ": inertia[1, 2], "ZZ": inertia[2, 2]}
        values.update({f"{name}{i}": value for name, value in entries.items()})
    return values


def evaluate(definition: dict, standard: dict) -> float:
    return sum(coefficient * standard[name] for name, coefficient in definition.items())


@pytest.mark.parametrize("path", DH_ROBOTS, ids=[p.stem for p in DH_ROBOTS])
def test_definitions_give_base_parameters(path, generated_robots):
    """The JSON beside the code: names, counts and values as the model's, and each definition on
    the robot file's standard parameters (computed here from the file) is base_parameters()."""
    generated = generated_robots(path)
    robot, python = generated.robot, generated.python()
    document = json.loads((generated.folder / f"{robot.name}_base_parameters.json").read_text())
    entries, beta = document["base_parameters"], python.base_parameters()
    assert [e["name"] for e in entries] == python.BASE_PARAMETER_NAMES
    assert document["count"]["total"] == python.BASE_PARAMETERS == beta.size
    np.testing.assert_array_equal([e["value"] for e in entries], beta)
    inertial = document["count"]["inertial"]
    standard = standard_parameters(robot)
    from_definitions = [evaluate(e["definition"], standard) for e in entries[:inertial]]
    error = relative_error(from_definitions, beta[:inertial])
    assert error <= TOLERANCE, f"{robot.name}: definitions vs base_parameters() {error:.3g}"


def header_terms(text: str) -> dict:
    """'XX1 - 0.5 MX2 + M3' -> {'XX1': 1.0, 'MX2': -0.5, 'M3': 1.0}."""
    terms, sign, coefficient = {}, 1.0, 1.0
    for token in text.split():
        if token in "+-":
            sign = -1.0 if token == "-" else 1.0
        elif token[0].isdigit():
            coefficient = float(token)
        else:
            terms[token], sign, coefficient = sign * coefficient, 1.0, 1.0
    return terms


def test_header_comment_gives_base_parameters(generated_robots):
    """The definitions as the C header prints them (12 significant digits, hence 1e-10),
    evaluated on the robot file's standard parameters, give base_parameters()."""
    generated = generated_robots(ROOT / "tests" / "robots" / "panda.yaml")
    text = generated.path(".h").read_text()
    assert "#define PANDA_BASE_PARAMETERS 57" in text
    comment = " ".join(" ".join(re.sub(r"^\s*/?\*", "", line) for line in text.splitlines()).split())
    python, standard = generated.python(), standard_parameters(generated.robot)
    beta, names = python.base_parameters(), python.BASE_PARAMETER_NAMES
    inertial = python.BASE_PARAMETERS - 2 * generated.robot.dof
    printed = [evaluate(header_terms(re.search(rf"beta\[{k}\] {names[k]} = ([^;]*);", comment).group(1)), standard)
               for k in range(inertial)]
    assert relative_error(printed, beta[:inertial]) <= 1e-10


# ---- parameters outside the dynamics ------------------------------------------------------------

def base_values(robot) -> np.ndarray:
    programs, _ = derive_model(robot)
    (program,) = [p for p in programs if p.spec.name == "base_parameters"]
    return np.array([float(x) for x in program.outputs[0]])


def with_first_link_inertia(robot, row, column, delta):
    first = robot.joints[0]
    inertia = np.array(first.inertia, float)
    inertia[row, column] += delta
    inertia[column, row] = inertia[row, column]
    return replace(robot, joints=(replace(first, inertia=tuple(map(tuple, inertia))),) + robot.joints[1:])


def test_parameter_outside_the_dynamics_leaves_base_parameters_unchanged():
    """The paper arm's first link only ever turns about the fixed z axis of joint 1, so its I_xx
    (about the centre of mass, an axis normal to z) enters no torque, while its I_zz does.
    Pinocchio confirms which is which; base_parameters() must follow, I_zz changing ZZR1 alone."""
    robot = load_robot(DEFAULT_ROBOT)
    outside, inside = with_first_link_inertia(robot, 0, 0, 0.25), with_first_link_inertia(robot, 2, 2, 1e-3)
    refs = {name: PinocchioReference(r) for name, r in (("robot", robot), ("outside", outside), ("inside", inside))}
    for q, dq, ddq in states(robot, 5):
        tau = refs["robot"].inverse_dynamics(q, dq, ddq)
        assert relative_error(refs["outside"].inverse_dynamics(q, dq, ddq), tau) < 1e-15
        assert relative_error(refs["inside"].inverse_dynamics(q, dq, ddq), tau) > 1e-6
    beta = base_values(robot)
    np.testing.assert_array_equal(base_values(outside), beta)
    changed = base_values(inside) - beta
    assert np.count_nonzero(changed) == 1 and changed[0] == pytest.approx(1e-3, rel=1e-12)


def test_casadi_regressor_and_base_parameters(generated_robots):
    generated = generated_robots(ROOT / "tests" / "robots" / "ur5.yaml")
    python, functions = generated.python(), casadi_model.load(generated.path(".casadi"))
    np.testing.assert_allclose(np.asarray(functions["base_parameters"]()["out"]).ravel(), python.base_parameters(),
                               rtol=0, atol=0)
    for q, dq, ddq in states(generated.robot, 5):
        Y = np.asarray(functions["regressor"](q, dq, ddq))
        assert relative_error(Y, python.regressor(q, dq, ddq)) <= TOLERANCE


def test_dependent_column_coefficients_are_exact():
    """rpr_standard has a grouped column that is a combination of others (not zero): its
    coefficients K, solved at 40 digits and rounded to double, reproduce it at fresh states
    (evaluated at 40 digits) to 1e-16 of its scale (observed 1.4e-17; a double-precision
    least-squares solve leaves 2e-15, which this would catch)."""
    import mpmath
    from talon_robotics.derive.mechanics import regressor
    from talon_robotics.derive.mechanics.chain import chain_from_robot
    from talon_robotics.derive.mechanics.dynamics import Dynamics
    from talon_robotics.derive.mechanics.graph import Graph
    from talon_robotics.derive.mechanics.kinematics import joint_symbols
    robot = load_robot(ROOT / "tests" / "robots_prismatic" / "rpr_standard.yaml")
    n = robot.dof
    q, dq, ddq = (joint_symbols(n, name) for name in ("q", "dq", "ddq"))
    dyn = Dynamics(Graph(), chain_from_robot(robot), q)
    columns = regressor.grouped_columns(dyn, dq, ddq)
    kept, _ = regressor.base_parameters(dyn, columns, q, dq, ddq)
    dependent = [k for k in range(len(columns)) if k not in kept and any(e != 0 for e in columns[k])]
    assert dependent, "rpr_standard no longer has a dependent non-zero column: pick another robot"
    evaluate, inputs = regressor._Evaluator(dyn.g, [e for c in columns for e in c]), [*q, *dq, *ddq]
    states = regressor.random_states(dyn, 12, np.random.default_rng(99))
    K = regressor.exact_coefficients(evaluate, inputs, columns, states[:len(kept) // n + 3], n, kept, dependent)
    with mpmath.workdps(regressor.DIGITS):
        W = regressor.stacked(evaluate, inputs, columns, states[6:], n, exact=True)
        for d, coefficients in zip(dependent, K):
            combination = [sum(mpmath.mpf(float(c)) * W[r, k] for c, k in zip(coefficients, kept)) for r in range(len(W))]
            scale = max(abs(x) for x in W[:, d])
            assert scale > 1e-3 and max(abs(a - b) for a, b in zip(combination, W[:, d])) < 1e-16 * scale
