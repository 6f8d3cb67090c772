"""The checked-in generated/ tree is what `derive` produces today, byte for byte."""
import difflib
import os
import subprocess
import sys

import pytest
from support.harness import ROOT
from talon_robotics.derive.input.robot import EMBEDDED_ROBOTS


def readable_diff(name, expected: bytes, actual: bytes, limit=40) -> str:
    try:
        lines = list(difflib.unified_diff(actual.decode().splitlines(), expected.decode().splitlines(),
                                          f"generated/{name} (checked in)", f"{name} (derive now)",
                                          lineterm=""))
    except UnicodeDecodeError:
        return f"{name}: binary content differs"
    more = f"\n... {len(lines) - limit} more diff lines" if len(lines) > limit else ""
    return "\n".join(lines[:limit]) + more


def derived_bytes(generated) -> dict:
    """File name -> bytes of what derive writes for the robot, from this session's derivation
    of it (conftest's generated_robots: the robot is derived once for every test that needs it)."""
    return {name: (c.encode() if isinstance(c, str) else c) for name, c in generated.result.files.items()}


@pytest.mark.parametrize("path", EMBEDDED_ROBOTS, ids=[p.stem for p in EMBEDDED_ROBOTS])
def test_checked_in_code_is_fresh(path, generated_robots):
    generated = generated_robots(path)
    robot = generated.robot
    folder = ROOT / "generated" / robot.name
    fresh = derived_bytes(generated)
    checked_in = {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()} if folder.is_dir() else {}
    problems = [f"missing from generated/{robot.name}: {n}" for n in sorted(fresh.keys() - checked_in.keys())]
    problems += [f"stale extra file generated/{robot.name}/{n}" for n in sorted(checked_in.keys() - fresh.keys())]
    problems += [readable_diff(f"{robot.name}/{n}", fresh[n], checked_in[n])
                 for n in sorted(fresh.keys() & checked_in.keys()) if fresh[n] != checked_in[n]]
    assert not problems, ("generated/ is stale; run `derive` to refresh it.\n" + "\n".join(problems))


def test_derive_is_deterministic_across_processes(tmp_path, generated_robots):
    """Same robot file, same bytes, whatever the hash seed of the process (set iteration
    order must never reach the output): `derive` in a process of another hash seed writes
    this process's derivation byte for byte.  The drone arm writes every kind of module."""
    seed = "2" if os.environ.get("PYTHONHASHSEED") == "1" else "1"     # not this process's
    out = tmp_path / seed
    env = {**os.environ, "PYTHONHASHSEED": seed}
    subprocess.run([sys.executable, "-m", "talon_robotics.derive", "-q", str(EMBEDDED_ROBOTS[2]), "--out", str(out)],
                   check=True, env=env, cwd=ROOT)
    assert {p.name: p.read_bytes() for p in sorted(out.iterdir())} == derived_bytes(generated_robots(EMBEDDED_ROBOTS[2]))
