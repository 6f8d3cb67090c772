"""The pipeline's own behaviour around the derivation (not its maths: the other tests)."""
from __future__ import annotations

import gc
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from talon_robotics.derive import pipeline
from talon_robotics.derive.codegen.program import lower
from talon_robotics.derive.control.law import ControlSymbols
from talon_robotics.derive.input.robot import RobotFileError, load_robot
from talon_robotics.derive.mechanics.chain import chain_from_robot
from talon_robotics.derive.mechanics.dynamics import Dynamics
from talon_robotics.derive.mechanics.graph import Graph
from talon_robotics.derive.mechanics.model import model_and_base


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


def test_the_entry_point_imports_with_the_collector_paused_then_runs_with_it(monkeypatch):
    """talon_robotics.derive.command (the console script, python -m): the imports made
    without collections, frozen, and the command itself run with the collector enabled
    (run() pauses it where it pays; a derive of several robots may collect in between)."""
    from talon_robotics.derive import cli

    from talon_robotics import derive
    seen = {}

    def recorded():
        seen.update(enabled=gc.isenabled(), frozen=gc.get_freeze_count())
    monkeypatch.setattr(cli, "command", recorded)
    try:
        derive.command()
    finally:
        gc.unfreeze()
        gc.enable()
    assert seen["enabled"] and seen["frozen"] > 0


def test_the_command_ends_without_teardown_yet_writes_and_prints_everything(tmp_path):
    """`python -m talon_robotics.derive` (cli.command: os._exit after main) with its output
    piped, as a script or CI reads it: every line printed up to the last (nothing lost in a
    buffer when the process ends), the exit codes kept (0, and 2 for a missing file), and the
    same files as main() in this process."""
    from talon_robotics.derive import cli
    from talon_robotics.derive.input.robot import DEFAULT_ROBOT
    out = tmp_path / "command"
    done = subprocess.run([sys.executable, "-m", "talon_robotics.derive", str(DEFAULT_ROBOT), "--out", str(out)],
                          check=False, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.strip().splitlines()
    assert lines[0].startswith("derive: ") and lines[-1].startswith("  derived in "), lines[-3:]
    assert cli.main(["-q", str(DEFAULT_ROBOT), "--out", str(tmp_path / "main")]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted(p.name for p in (tmp_path / "main").iterdir()) and len(names) == int(lines[-1].split()[-4])
    for name in names:
        assert (out / name).read_bytes() == (tmp_path / "main" / name).read_bytes(), name
    failed = subprocess.run([sys.executable, "-m", "talon_robotics.derive", str(tmp_path / "missing.yaml")],
                            check=False, capture_output=True, text=True)
    assert failed.returncode == 2 and failed.stderr.startswith("derive: error: "), failed.stderr


# ---- run(jobs=2): the model's half in a forked worker ------------------------------------------

needs_fork = pytest.mark.skipif(not pipeline.can_fork(), reason="run(jobs=2) forks on Linux only")
ROBOTS = Path(__file__).resolve().parent.parent / "derive" / "input" / "robots"


def _same_run(robot, **kwargs):
    one, two = pipeline.run(robot, **kwargs), pipeline.run(robot, jobs=2, **kwargs)
    assert sorted(one.files) == sorted(two.files)
    for name in one.files:
        assert one.files[name] == two.files[name], name
    assert one.operation_counts() == two.operation_counts()
    assert one.gain_sets == two.gain_sets and one.warnings == two.warnings
    assert [p.spec.name for p in one.control_programs] == [p.spec.name for p in two.control_programs]
    assert two.programs == [] and two.aerial_programs == []
    return one, two


@needs_fork
def test_two_jobs_write_what_one_writes():
    """The paper arm with every controller: the same files, operation counts (the listing
    of `derive`), gains and warnings, the model's programs staying in the worker."""
    _, two = _same_run(load_robot(ROBOTS / "paper_arm.yaml"))
    assert {"gains", "mass_matrix", "computed_torque_step", "total"} <= set(two.seconds)


@needs_fork
def test_two_jobs_uncounted_write_the_same_files_and_refuse_to_count():
    """run(jobs=2, operation_counts=False), as `derive -q` runs: the same files, and no
    operation counts rather than the controllers' alone."""
    robot = load_robot(ROBOTS / "paper_arm.yaml")
    one, two = pipeline.run(robot, controllers=("pd_gravity",)), \
        pipeline.run(robot, controllers=("pd_gravity",), jobs=2, operation_counts=False)
    assert one.files == two.files and two.model_counts is None
    with pytest.raises(ValueError, match="operation_counts=False"):
        two.operation_counts()
    assert len(pipeline.run(robot, controllers=(), operation_counts=False).operation_counts()) == len(one.programs)


@needs_fork
def test_two_jobs_write_what_one_writes_where_the_regressor_would_renumber_the_laws():
    """A 6-joint arm, whose controllers' files would change if the laws' graph held the
    regressor's intermediates (numbered before theirs): both ways derive the regressor on a
    copy of the model's graph (pipeline._identified), after the fork in the worker."""
    _same_run(load_robot(Path(__file__).resolve().parent / "robots" / "chain6_modified.yaml"))


def test_the_regressor_is_derived_on_a_copy_of_the_model_s_graph():
    """_identified leaves the controllers' graph as it was; the copy holds every definition
    the model's specs read, so all of them lower on it."""
    robot = load_robot(ROBOTS / "paper_arm.yaml")
    s = pipeline._symbolic(robot, ())
    before = dict(s.graph.definitions)
    specs, base, graph = pipeline._identified(s)
    assert s.graph.definitions == before == s.model_graph.definitions and len(graph.definitions) > len(before)
    assert all(graph.definitions[symbol] == expr for symbol, expr in before.items())
    assert [spec.name for spec in specs][-2:] == ["regressor", "base_parameters"] and base.count == len(base.names)
    assert [lower(spec, graph).spec.name for spec in specs] == [spec.name for spec in specs]


@pytest.mark.parametrize("name", ["paper_arm.yaml", "chain6_modified.yaml"])
def test_the_model_is_derived_as_in_one_go_after_m_c_and_g(name):
    """Only M, C and G are derived before the fork (s.specs); _identified derives the rest on
    its copy of the graph, numbered as model_and_base numbers them in one go on one graph
    (so the model's files are what they were), and the laws extend only their own graph."""
    path = ROBOTS / name if (ROBOTS / name).is_file() else Path(__file__).resolve().parent / "robots" / name
    robot = load_robot(path)
    s = pipeline._symbolic(robot, None)
    assert [spec.name for spec in s.specs] == ["mass_matrix", "coriolis_matrix", "gravity_torque"]
    specs, base, graph = pipeline._identified(s)
    chain = chain_from_robot(robot)
    one_go = Graph()
    reference, reference_base = model_and_base(chain, one_go, Dynamics(one_go, chain, ControlSymbols(robot.dof).q))
    assert [(spec.name, [a.expressions for a in spec.outputs]) for spec in specs] == \
        [(spec.name, [a.expressions for a in spec.outputs]) for spec in reference]
    assert graph.definitions == one_go.definitions and base.names == reference_base.names
    model = dict(graph.definitions)
    pipeline._wrapped_laws(robot, s)     # the laws extend s.graph, not the model's copy
    assert graph.definitions == model and len(s.graph.definitions) > len(s.model_graph.definitions)
    assert all(s.graph.definitions[k] == e for k, e in s.model_graph.definitions.items())


@needs_fork
def test_two_jobs_write_the_flight_controller_and_the_coupled_model_too():
    """A robot with a platform: the coupled model is derived in the worker, the flight
    controller here."""
    one, _ = _same_run(load_robot(ROBOTS / "paper_drone_arm.yaml"), controllers=())
    assert any(name.startswith("aerial ") for name, _ in one.operation_counts())


@needs_fork
def test_a_singular_mass_matrix_is_the_same_error_with_two_jobs(tmp_path):
    """M(q) singular: check_mass_matrix (in this process, before the laws) raises the same
    one-line RobotFileError as with one process."""
    data = yaml.safe_load((ROBOTS / "paper_arm.yaml").read_text())
    data["joints"][1].update(mass=0.0, com=[0, 0, 0], inertia=[0, 0, 0, 0, 0, 0])
    data.pop("payload", None)
    path = tmp_path / "massless.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(RobotFileError, match=r"joints\[1\]: moves no mass") as serial:
        pipeline.run(load_robot(path))
    with pytest.raises(RobotFileError) as forked:
        pipeline.run(load_robot(path), jobs=2)
    assert str(forked.value) == str(serial.value)


@needs_fork
def test_a_failing_worker_s_error_is_raised_here(monkeypatch):
    """The model's files fail to render (in the worker): this process redoes the worker's
    half and raises the same error as with one process."""
    def failing(robot, programs, base):
        raise RobotFileError(robot.source, "joints", f"cannot render {len(programs)} programs")
    monkeypatch.setattr(pipeline, "model_files", failing)
    robot = load_robot(ROBOTS / "paper_arm.yaml")
    with pytest.raises(RobotFileError, match="cannot render") as serial:
        pipeline.run(robot, controllers=("pd_gravity",))
    with pytest.raises(RobotFileError) as forked:
        pipeline.run(robot, jobs=2, controllers=("pd_gravity",))
    assert str(forked.value) == str(serial.value)


@needs_fork
@pytest.mark.parametrize("path, controllers", [(ROBOTS / "paper_arm.yaml", ("pd_gravity",)),
                                               (Path(__file__).resolve().parent / "robots" / "chain6_modified.yaml", None)],
                         ids=["paper_arm", "chain6_every_law"])
def test_a_worker_that_dies_is_replaced_by_this_process(monkeypatch, path, controllers):
    """The worker ends without a message (killed, out of memory): its half runs here, and
    writes what one process writes.  On the 6-joint arm with every law, this process's graph
    then holds the laws' intermediates, and the regressor must still be numbered as the
    model left the graph."""
    parent, stage = os.getpid(), pipeline._model_stage

    def dying(*args):
        if os.getpid() != parent:
            os._exit(3)
        return stage(*args)
    monkeypatch.setattr(pipeline, "_model_stage", dying)
    robot = load_robot(path)
    files = pipeline.run(robot, jobs=2, controllers=controllers).files
    monkeypatch.undo()
    expected = pipeline.run(robot, controllers=controllers).files
    assert sorted(files) == sorted(expected)
    assert [name for name in files if files[name] != expected[name]] == []


def test_jobs_must_be_a_positive_whole_number(capsys):
    from talon_robotics.derive import cli
    for bad in ("0", "-1", "two"):
        with pytest.raises(SystemExit) as exit_:
            cli.main(["-j", bad, "--out", "unused"])
        assert exit_.value.code == 2
        assert "--jobs: expected a whole number of processes, at least 1" in capsys.readouterr().err


def test_two_jobs_are_the_default_only_with_one_python_thread(monkeypatch):
    """A program with other threads (a notebook's, a server's) derives in one process unless
    it asks for -j: a fork would copy none of them, and a lock one of them held stays held."""
    import threading

    from talon_robotics.derive import cli
    monkeypatch.setattr(pipeline, "can_fork", lambda: True)
    monkeypatch.setattr(cli, "can_fork", lambda: True)
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 1}, raising=False)
    monkeypatch.setattr(threading, "active_count", lambda: 1)    # the suite may run threads of its own
    assert cli.default_jobs() == 2
    monkeypatch.setattr(threading, "active_count", lambda: 2)
    assert cli.default_jobs() == 1
    monkeypatch.setattr(threading, "active_count", lambda: 1)
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0}, raising=False)
    assert cli.default_jobs() == 1
