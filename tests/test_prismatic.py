"""Prismatic joints in DH robot files: the generated Python and C against Pinocchio (its PZ
joint, tests/support/reference.py), the Jacobian's prismatic column, the energy identities,
and the robot file's `type` and `theta` fields."""
import numpy as np
import pytest
from support.harness import ROOT, relative_error
from support.reference import PinocchioReference, random_state
from talon_robotics.derive.input.robot import RobotFileError, load_robot
from test_dynamics_reference import TOLERANCE, comparisons

PRISMATIC_ROBOTS = sorted((ROOT / "tests" / "robots_prismatic").glob("*.yaml"))
IDS = [p.stem for p in PRISMATIC_ROBOTS]


@pytest.fixture(scope="module")
def generated(generated_robots):
    return generated_robots          # conftest's: each robot derived once per session


def worst_errors(model, robot, count=20):
    ref, rng, worst = PinocchioReference(robot), np.random.default_rng(3), {}
    for _ in range(count):
        for name, actual, expected in comparisons(model, ref, *random_state(robot, rng)):
            assert np.shape(actual) == np.shape(expected), name
            worst[name] = max(worst.get(name, 0.0), relative_error(actual, expected))
    return worst


@pytest.mark.parametrize("path", PRISMATIC_ROBOTS, ids=IDS)
def test_python_matches_pinocchio(path, generated):
    g = generated(path)
    failing = {k: v for k, v in worst_errors(g.python(), g.robot).items() if v > TOLERANCE}
    assert not failing, failing


@pytest.mark.parametrize("path", PRISMATIC_ROBOTS, ids=IDS)
def test_c_matches_pinocchio(path, generated, c_models):
    g = generated(path)
    failing = {k: v for k, v in worst_errors(c_models(path), g.robot).items() if v > TOLERANCE}
    assert not failing, failing


def test_prismatic_jacobian_column_is_the_axis(generated):
    """A prismatic column: linear part the sliding axis (unit), angular part zero; and moving
    q along it moves the tip by exactly that vector."""
    g = generated(PRISMATIC_ROBOTS[0])
    model = g.python()
    q = np.array([0.3, 0.2, -0.4])
    J = model.jacobian(q)
    np.testing.assert_allclose(J[3:, 1], 0.0, atol=0.0)
    assert abs(np.linalg.norm(J[:3, 1]) - 1.0) < 1e-14
    step = np.array([0.0, 0.01, 0.0])
    moved = model.end_effector_pose(q + step)[:3, 3] - model.end_effector_pose(q)[:3, 3]
    np.testing.assert_allclose(moved, 0.01 * J[:3, 1], atol=1e-14)


@pytest.mark.parametrize("path", PRISMATIC_ROBOTS, ids=IDS)
def test_prismatic_joints_need_no_trigonometry(path, generated):
    """Only revolute joints bring a sin and a cos: a prismatic displacement enters linearly."""
    g = generated(path)
    revolute = sum(j.type == "revolute" for j in g.robot.joints)
    trig = {p.spec.name: p.ops["trig"] for p in g.result.programs}
    assert max(trig.values()) <= 2 * revolute, trig


def _write(tmp_path, text):
    path = tmp_path / "robot.yaml"
    path.write_text(text)
    return path


BASE = """name: one
dh: standard
gravity: [0, 0, -9.81]
joints:
  - {a: 0.1, alpha: 0, d: 0, mass: 1, com: [0, 0, 0], inertia: [1, 1, 1, 0, 0, 0]%s}
"""


def test_type_defaults_to_revolute(tmp_path):
    assert load_robot(_write(tmp_path, BASE % "")).joints[0].type == "revolute"
    assert load_robot(_write(tmp_path, BASE % ", type: prismatic, theta: 0.3")).joints[0].theta == 0.3


@pytest.mark.parametrize("extra, field, words", [
    (", type: sliding", "joints[0].type", "unknown joint type 'sliding'; expected 'revolute' or 'prismatic'"),
    (", theta: 0.2", "joints[0].theta", "for prismatic joints only"),
    (", type: prismatic, theta: abc", "joints[0].theta", "expected a number"),
])
def test_bad_type_fields(tmp_path, extra, field, words):
    with pytest.raises(RobotFileError) as info:
        load_robot(_write(tmp_path, BASE % extra))
    assert info.value.field == field and words in info.value.message
