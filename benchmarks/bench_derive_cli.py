"""The `derive` command end to end (every controller, every file written), this tree against a
git revision of it, alternating in the same minutes; then where this tree's time goes.

    python benchmarks/bench_derive_cli.py [ROBOT.yaml ...] [--baseline REV] [--runs N] [--jobs 1,2] [--no-phases]

Each run is a fresh `python -m talon_robotics.derive -q -j N ROBOT --out DIR` (imports
included, as a user runs it), this tree with each `-j` of --jobs (1: one process; 2: the
model's half in a forked second process, derive's default on a Linux machine with two CPUs).
The revision's derive/, src/ and templates/ are exported with `git archive` into a temporary
folder (the repository is not touched) and run the same way, without -j (which it may not
know); the outputs are compared file by file (they must be byte-identical unless the output
changed on purpose), and this tree's -j 2 against its -j 1.
The best and the median of the runs are printed with the load average, since the machine may
be shared.  Targets (issue 13): the Panda under 3 s, the UR5 under 2 s.

The phases are CPU seconds of one in-process run of this tree, measured by wrapping the
pipeline's stages (exclusive times: a stage's own, without the stages it calls).
"""
from __future__ import annotations

import argparse
import collections
import filecmp
import functools
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEFAULT = [ROOT / "tests" / "robots" / f for f in ("ur5.yaml", "panda.yaml")]
TARGETS = {"ur5": 2.0, "panda": 3.0}
# derive before issue 13's speed-ups (the first of them is the commit after this one)
BASELINE = "7aad7c4"


def package(tree: Path, folder: Path) -> Path:
    """A talon_robotics package of an exported tree's folders (symlinks), for PYTHONPATH."""
    pkg = folder / "talon_robotics"
    shutil.copytree(tree / "src" / "talon_robotics", pkg)
    (pkg / "derive").symlink_to(tree / "derive")
    (tree / "derive" / "templates").symlink_to(tree / "templates")
    return folder


def exported(revision: str, folder: Path) -> Path:
    """derive/, src/ and templates/ of a git revision, in folder/tree."""
    tree = folder / "tree"
    tree.mkdir()
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", revision, "derive", "src", "templates"],
                             check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(tree)], input=archive, check=True)
    return tree


def derive_seconds(pythonpath: Path | None, robot: Path, out: Path, options: tuple = ()) -> float:
    """One `derive` run; pythonpath None: the installed talon_robotics (this tree, editable).
    Bytecode is cached as an installed package's is (pip compiles it): the first, untimed run
    of each tree writes it, even where PYTHONDONTWRITEBYTECODE is set."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env.update({"PYTHONPATH": str(pythonpath)} if pythonpath else {})
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "talon_robotics.derive", "-q", *options, str(robot), "--out", str(out)],
                   check=True, env=env, cwd=out.parent)
    return time.perf_counter() - start


def differing(a: Path, b: Path) -> list[str]:
    names = sorted({p.name for p in a.iterdir()} | {p.name for p in b.iterdir()})
    return [n for n in names if not ((a / n).is_file() and (b / n).is_file()
                                     and filecmp.cmp(a / n, b / n, shallow=False))]


def compare(robots, revision: str, runs: int, jobs: list[int]) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        (tmp / "base").mkdir()
        this = None
        base = package(exported(revision, tmp / "base"), tmp / "base") if revision else None
        print(f"`derive ROBOT` with every controller, {runs} runs each, this tree with -j "
              + " and -j ".join(map(str, jobs)) + (f", alternating with revision {revision}" if base else ""))
        print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
        header = f"{'robot':<8} {'jobs':>4} {'best [s]':>9} {'median':>7} {'target':>7}"
        if base:
            header += f" {revision + ' best':>14} {'median':>7} {'ratio':>6}  output"
        print(header)
        for robot in robots:
            name = robot.stem
            mine, theirs = {j: [] for j in jobs}, []
            derive_seconds(this, robot, tmp / "warm_up")           # compiles the bytecode
            if base:
                derive_seconds(base, robot, tmp / "warm_up")
            for k in range(runs):
                for j in jobs:
                    mine[j].append(derive_seconds(this, robot, tmp / f"out_this_{name}_{j}", ("-j", str(j))))
                if base:
                    theirs.append(derive_seconds(base, robot, tmp / f"out_base_{name}"))
            for j in jobs:
                line = (f"{name:<8} {j:>4} {min(mine[j]):>9.2f} {statistics.median(mine[j]):>7.2f} "
                        f"{TARGETS.get(name, float('nan')):>7.1f}")
                if base:
                    diff = differing(tmp / f"out_this_{name}_{j}", tmp / f"out_base_{name}")
                    line += (f" {min(theirs):>14.2f} {statistics.median(theirs):>7.2f} {min(mine[j]) / min(theirs):>6.2f}"
                             f"  {'identical' if not diff else 'differs: ' + ', '.join(diff)}")
                print(line)
            for j in jobs[1:]:
                diff = differing(tmp / f"out_this_{name}_{jobs[0]}", tmp / f"out_this_{name}_{j}")
                print(f"{name:<8} -j {j} against -j {jobs[0]}: {'identical' if not diff else 'DIFFERS: ' + ', '.join(diff)}")
        print(f"load average after: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


def phases(robot_path: Path) -> None:
    """CPU seconds per pipeline stage of one in-process run (exclusive times)."""
    from talon_robotics.derive import cli  # noqa: F401  (first: sets sympy's cache size as the command does)
    import sympy as sp
    from talon_robotics.derive import pipeline
    from talon_robotics.derive.codegen import program
    from talon_robotics.derive.codegen.c import backend as c_backend
    from talon_robotics.derive.codegen.python import backend as python_backend
    from talon_robotics.derive.control import gains
    from talon_robotics.derive.input.robot import load_robot

    seconds, stack = collections.Counter(), []

    def timed(module, name, label):
        function = getattr(module, name)

        @functools.wraps(function)
        def wrapper(*args, **kwargs):
            start = time.process_time()
            stack.append(label)
            try:
                return function(*args, **kwargs)
            finally:
                stack.pop()
                spent = time.process_time() - start
                seconds[label] += spent
                if stack:
                    seconds[stack[-1]] -= spent
        setattr(module, name, wrapper)
        return function

    stages = [(program, "cse", "the CSE (derive/codegen/cse.py)"), (pipeline, "lower", "lowering, besides the CSE"),
              (pipeline, "shared_specs", "the model's sympy derivation"),
              (pipeline, "model_only_specs", "the model's sympy derivation"),
              (pipeline, "identification_specs", "the regressor and the base parameters"),
              (gains, "robot_ranges", "robot-aware gains (numeric)"),
              (pipeline, "control_specs", "controller specs"),
              (c_backend, "function_context", "printing C"), (python_backend, "function_context", "printing Python"),
              (pipeline, "render_module", "rendering: templates, CasADi's file")]
    originals = [(module, name, timed(module, name, label)) for module, name, label in stages]
    try:
        robot = load_robot(robot_path)
        start = time.process_time()
        pipeline.run(robot)
        total = time.process_time() - start
    finally:
        for module, name, function in originals:
            setattr(module, name, function)
    seconds["the rest: the laws' sympy derivation, flight control, checks"] = total - sum(seconds.values())
    print(f"\nwhere {robot.name}'s derive time goes (CPU s of one in-process run, sympy {sp.__version__}):")
    for label, spent in seconds.most_common():
        print(f"  {label:<56} {spent:6.2f}  {100 * spent / total:4.0f} %")
    print(f"  {'total':<56} {total:6.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("robots", nargs="*", type=Path)
    parser.add_argument("--baseline", default=BASELINE, help="git revision to compare with ('' for none; "
                        "default %(default)s, derive before issue 13)")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--jobs", default="1,2", help="this tree's `derive -j` values, comma-separated "
                        "(default %(default)s: one process, and the model's half in a second one)")
    parser.add_argument("--no-phases", action="store_true")
    args = parser.parse_args()
    robots = [p.resolve() for p in args.robots or DEFAULT]
    compare(robots, args.baseline, args.runs, [int(j) for j in args.jobs.split(",")])
    if not args.no_phases:
        for robot in robots:
            phases(robot)


if __name__ == "__main__":
    main()
