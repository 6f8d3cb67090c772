"""Shared fixtures: each robot is derived once per test session into a temporary folder."""
import pytest
from support.ahead import Ahead, robots_in_order
from support.harness import ALL_ROBOT_FILES, ROOT, CModule

#: The robot files tests parametrise with (generated_robots derives them ahead).
PARAMETRISED_ROBOTS = ALL_ROBOT_FILES + sorted((ROOT / "tests" / "robots_prismatic").glob("*.yaml"))
_planned = []


def pytest_collection_finish(session):
    _planned[:] = robots_in_order(session.items, PARAMETRISED_ROBOTS)


@pytest.fixture(scope="session")
def generated_robots(tmp_path_factory):
    """Robot file path -> Generated, derived once for the session: the robots the selected
    tests are parametrised with are derived ahead in a second process (support/ahead.py)."""
    cache = {}
    ahead = Ahead(_planned, lambda path: tmp_path_factory.mktemp(path.stem))

    def get(path):
        if path not in cache:
            cache[path] = ahead.get(path)
        return cache[path]
    yield get
    ahead.close()


@pytest.fixture(scope="session")
def c_models(generated_robots):
    """(robot file, single precision?) -> CModule, compiled once per session."""
    cache = {}

    def get(path, single=False):
        key = (path, single)
        if key not in cache:
            cache[key] = CModule(generated_robots(path), single=single)
        return cache[key]
    return get


def robot_id(path):
    return path.stem


ROBOT_PARAMS = dict(argvalues=ALL_ROBOT_FILES, ids=[p.stem for p in ALL_ROBOT_FILES])
