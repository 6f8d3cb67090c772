"""The generated Python and C against an independent implementation (Pinocchio, see
reference.py), for the paper arm and chains of 3, 6 and 7 joints in both DH conventions."""
import numpy as np
import pytest
from conftest import ROBOT_PARAMS
from support.harness import comparisons, relative_error
from support.reference import PinocchioReference, random_state

TOLERANCE = 1e-9
STATES = 25


def states(robot, count=STATES, seed=1):
    rng = np.random.default_rng(seed)
    return [random_state(robot, rng) for _ in range(count)]


def assert_agree(model, generated):
    ref = PinocchioReference(generated.robot)
    worst = {}
    for state in states(generated.robot):
        for name, actual, expected in comparisons(model, ref, *state):
            assert np.shape(actual) == np.shape(expected), name
            worst[name] = max(worst.get(name, 0.0), relative_error(actual, expected))
    failing = {k: v for k, v in worst.items() if v > TOLERANCE}
    assert not failing, f"{generated.name}: relative errors above {TOLERANCE}: {failing}"


@pytest.mark.parametrize("path", **ROBOT_PARAMS)
def test_generated_python_matches_pinocchio(path, generated_robots):
    generated = generated_robots(path)
    assert_agree(generated.python(), generated)


@pytest.mark.parametrize("path", **ROBOT_PARAMS)
def test_generated_c_matches_pinocchio(path, generated_robots, c_models):
    assert_agree(c_models(path), generated_robots(path))


def test_python_batch_evaluation_matches_single_states(generated_robots):
    """A batch of states gives the same numbers as one state at a time."""
    from support.harness import ALL_ROBOT_FILES
    generated = generated_robots(ALL_ROBOT_FILES[-1])
    model = generated.python()
    q, dq, ddq, tau = (np.array(x) for x in zip(*states(generated.robot, 8)))
    batch = model.inverse_dynamics(q, dq, ddq)
    assert batch.shape == q.shape
    single = np.array([model.inverse_dynamics(*s) for s in zip(q, dq, ddq)])
    np.testing.assert_array_equal(batch, single)
    assert model.mass_matrix(q).shape == q.shape + (q.shape[-1],)
