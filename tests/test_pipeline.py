"""The pipeline's own behaviour around the derivation (not its maths: the other tests)."""
from __future__ import annotations

import gc
import subprocess
import sys

import pytest
from talon_robotics.derive import pipeline


def test_the_pipeline_pauses_the_cycle_collector_and_restores_it():
    """pipeline.without_cycle_collection: paused inside, as it was after (enabled or not),
    also when the function raises."""
    seen = []
    paused = pipeline.without_cycle_collection(lambda fail: seen.append(gc.isenabled()) or fail and 1 / 0)
    assert gc.isenabled()
    paused(False)
    assert gc.isenabled() and seen == [False]
    with pytest.raises(ZeroDivisionError):
        paused(True)
    assert gc.isenabled()
    gc.disable()
    try:
        paused(False)
        assert not gc.isenabled()
    finally:
        gc.enable()


def test_the_command_ends_without_teardown_yet_writes_and_prints_everything(tmp_path):
    """`python -m talon_robotics.derive` (cli.command: os._exit after main) with its output
    piped, as a script or CI reads it: every line printed up to the last (nothing lost in a
    buffer when the process ends), the exit codes kept (0, and 2 for a missing file), and the
    same files as main() in this process."""
    from talon_robotics.derive import cli
    from talon_robotics.derive.input.robot import DEFAULT_ROBOT
    out = tmp_path / "command"
    done = subprocess.run([sys.executable, "-m", "talon_robotics.derive", str(DEFAULT_ROBOT), "--out", str(out)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.strip().splitlines()
    assert lines[0].startswith("derive: ") and lines[-1].startswith("  derived in "), lines[-3:]
    assert cli.main(["-q", str(DEFAULT_ROBOT), "--out", str(tmp_path / "main")]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted(p.name for p in (tmp_path / "main").iterdir()) and len(names) == int(lines[-1].split()[-4])
    for name in names:
        assert (out / name).read_bytes() == (tmp_path / "main" / name).read_bytes(), name
    failed = subprocess.run([sys.executable, "-m", "talon_robotics.derive", str(tmp_path / "missing.yaml")],
                            capture_output=True, text=True)
    assert failed.returncode == 2 and failed.stderr.startswith("derive: error: "), failed.stderr
