"""The `derive` command: robot file in, generated C, Python and CasADi code out."""
from __future__ import annotations

import argparse
import os
import sys
import threading
from pathlib import Path

# sympy memoises its constructors in an LRU cache of 1,000 entries by default, which a 7-joint
# arm's derivation overflows many times; read once, when sympy is first imported (below).
os.environ.setdefault("SYMPY_CACHE_SIZE", "200000")

from . import __version__  # noqa: E402  (after the cache size)
from .codegen.render import write_files
from .control import registry
from .control.law import LawError
from .input.robot import EMBEDDED_ROBOTS, RobotFileError, load_robot
from .input.urdf import load_urdf
from .pipeline import can_fork, run


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="derive",
        description="Derive a robot's kinematics, dynamics and controllers symbolically and "
                    "write them as C, Python and CasADi code.")
    embedded = ", ".join(p.name for p in EMBEDDED_ROBOTS)
    p.add_argument("robots", nargs="*", type=Path, metavar="ROBOT.yaml",
                   help=f"robot files (YAML, or URDF: *.urdf). Default: the embedded paper arms ({embedded})")
    p.add_argument("--out", type=Path, default=None,
                   help="output folder: for one robot the folder itself, for several DIR/<name>/ "
                        "(default: generated/<name>/ under the current folder)")
    p.add_argument("--controllers", default=None, metavar="NAME,NAME",
                   help="comma-separated controllers to generate (default: all: "
                        f"{', '.join(e.name for e in registry.laws())})")
    urdf = p.add_argument_group("URDF input (ROBOT.urdf)")
    urdf.add_argument("--base", metavar="LINK", help="base link of the chain (default: the root)")
    urdf.add_argument("--tip", metavar="LINK", help="tip link (default: the single leaf)")
    urdf.add_argument("--name", help="robot name (default: the URDF's, made a C identifier)")
    urdf.add_argument("--gravity", nargs=3, type=float, metavar=("GX", "GY", "GZ"),
                      help="gravity in the base link frame; with --floating the world's, z up "
                           "(default: 0 0 -9.81)")
    urdf.add_argument("--floating", action="store_true",
                      help="the root link (with the bodies fixed to it) is a free-flying platform "
                           "under the arm: the aerial model too, its input a body wrench")
    urdf.add_argument("--inertia-check", choices=("error", "warn"), default="error",
                      help="non-physical inertias: reject (default) or warn and keep")
    jobs = default_jobs()
    p.add_argument("-j", "--jobs", type=_jobs, default=jobs, metavar="N",
                   help="processes per robot: 2 derives the model's functions in a second process "
                        "while the controllers are derived (Linux; more act as 2); 1 keeps to one "
                        f"(default: {jobs} on this machine; the files are the same)")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
    p.add_argument("--version", action="version", version=f"derive {__version__}")
    return p


def default_jobs() -> int:
    """2 where a second CPU is this process's to use, run() can fork, and the process runs
    one Python thread (a fork copies no other thread, and a lock another thread held, the
    output stream's say, would stay held in the worker: main() called in a program with
    threads derives in one process unless given -j), else 1."""
    cpus = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    return 2 if cpus >= 2 and can_fork() and threading.active_count() == 1 else 1


def _jobs(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a whole number of processes, at least 1, got {text!r}")
    return value


def main(argv: list[str] | None = None) -> int:
    cli = parser()
    args = cli.parse_args(argv)
    paths = args.robots or list(EMBEDDED_ROBOTS)
    say = (lambda *a: None) if args.quiet else (lambda *a: print(*a, flush=True))
    warn = (lambda line: None) if args.quiet else (lambda line: print(f"derive: warning: {line}",
                                                                      file=sys.stderr, flush=True))
    try:   # every file and name is validated before anything is written
        controllers = selected_controllers(args.controllers)
        robots = [load_any(path, args, cli) for path in paths]
    except (RobotFileError, LawError) as error:
        print(f"derive: error: {error}", file=sys.stderr)
        return 2
    for path, robot in zip(paths, robots):
        out_dir = (args.out if len(paths) == 1 else args.out / robot.name) if args.out \
            else Path("generated") / robot.name
        try:
            derive_one(path, robot, out_dir, say, warn, controllers, list_ops=not args.quiet, jobs=args.jobs)
        except (LawError, RobotFileError) as error:   # rotors too weak, a joint moving nothing; nothing written
            print(f"derive: error: {error}", file=sys.stderr)
            return 2
        except OSError as error:
            print(f"derive: error: cannot write {out_dir}: {error.strerror or error}", file=sys.stderr)
            return 1
    return 0


URDF_OPTIONS = ("base", "tip", "name", "gravity")


def load_any(path: Path, args, cli):
    """A robot file, or a URDF (by its suffix) with the URDF options."""
    if path.suffix.lower() == ".urdf":
        return load_urdf(path, base=args.base, tip=args.tip, name=args.name, gravity=args.gravity,
                         inertia_check=args.inertia_check, floating=args.floating)
    given = [f"--{o}" for o in URDF_OPTIONS if getattr(args, o) is not None]
    given += ["--inertia-check"] * (args.inertia_check != "error") + ["--floating"] * args.floating
    if given:
        cli.error(f"{', '.join(given)} apply to a .urdf file only "
                  "(a robot file says base, tip, name, gravity, inertia_check, floating itself)")
    return load_robot(path)


def selected_controllers(text: str | None) -> list[str] | None:
    """--controllers: the names in registry order, None for all; an unknown name raises
    LawError naming the closest known one."""
    if text is None:
        return None
    names = [name.strip() for name in text.split(",") if name.strip()]
    if not names:
        raise LawError("--controllers: no controller named (known: "
                       f"{', '.join(e.name for e in registry.laws())})")
    for name in names:
        try:
            registry.get(name)
        except LawError as error:
            raise LawError(f"--controllers: {error}") from None
    return [e.name for e in registry.laws() if e.name in names]


def derive_one(path: Path, robot, out_dir: Path, say, warn=lambda line: None, controllers=None,
               list_ops: bool = True, jobs: int = 1) -> None:
    say(f"derive: {robot.name} ({robot.dof} joints, {robot.convention}) from {path}")
    for line in robot.notes:
        say(f"  {line}")
    for line in robot.warnings:
        warn(line)
    result = run(robot, progress=lambda message: say(f"  ... {message}"), controllers=controllers, jobs=jobs,
                 operation_counts=list_ops)
    for line in result.warnings:
        warn(line)
    write_files(result.files, out_dir)
    for name, ops in result.operation_counts() if list_ops else ():   # counting walks every program
        say(f"  {name:<24} {ops['total']:>6} ops  ({ops['mul']} mul, {ops['add']} add, "
            f"{ops['div']} div, {ops['trig']} trig, {ops['sqrt'] + ops['other']} other)")
    if "gains" in result.seconds:
        say(f"  default gains from the robot in {result.seconds['gains']:.2f} s")
    say(f"  derived in {result.seconds['total']:.2f} s; wrote {len(result.files)} files to {out_dir}")


def command() -> None:
    """The `derive` command (console script and ``python -m``): main(), then the process ends
    without tearing its heap down.  A derivation leaves millions of sympy objects in sympy's
    and derive's caches; freeing them one by one at interpreter exit took about 1 s of a
    6-joint arm's 6 s.  Every file written is closed by then (write_files), and the streams
    are flushed here; nothing of derive runs at exit.  main() itself returns normally (the
    tests and other Python callers call it in-process)."""
    code = main()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


if __name__ == "__main__":
    command()
