"""Shared fixtures: each robot is derived once per test session into a temporary folder."""
import pytest
from support.harness import ALL_ROBOT_FILES, CModule, generate_file


@pytest.fixture(scope="session")
def generated_robots(tmp_path_factory):
    """Robot file path -> Generated, derived lazily and cached for the session."""
    cache = {}

    def get(path):
        if path not in cache:
            cache[path] = generate_file(path, tmp_path_factory.mktemp(path.stem))
        return cache[path]
    return get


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
