"""The `derive` command: robot file in, generated C, Python and CasADi code out."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import __version__
from .codegen import write_files
from .pipeline import run
from .robot import DEFAULT_ROBOT, RobotFileError, load_robot


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="derive",
        description="Derive a robot's kinematics, dynamics and controllers symbolically and "
                    "write them as C, Python and CasADi code.")
    p.add_argument("robot", nargs="?", type=Path, default=None,
                   help=f"robot file (YAML). Default: the embedded paper arm ({DEFAULT_ROBOT.name})")
    p.add_argument("--out", type=Path, default=None,
                   help="output folder (default: generated/<name>/ under the current folder)")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
    p.add_argument("--version", action="version", version=f"derive {__version__}")
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    path = args.robot or DEFAULT_ROBOT
    say = (lambda *a: None) if args.quiet else (lambda *a: print(*a, flush=True))
    try:
        robot = load_robot(path)
    except RobotFileError as error:
        print(f"derive: error: {error}", file=sys.stderr)
        return 2
    out_dir = args.out or Path("generated") / robot.name
    say(f"derive: {robot.name} ({robot.dof} joints, {robot.dh} DH) from {path}")
    result = run(robot, progress=lambda message: say(f"  ... {message}"))
    write_files(result.files, out_dir)
    for program in result.programs:
        ops = program.ops
        say(f"  {program.spec.name:<20} {ops['total']:>6} ops  ({ops['mul']} mul, {ops['add']} add, "
            f"{ops['div']} div, {ops['trig']} trig)")
    say(f"  derived in {result.seconds['total']:.2f} s; wrote {len(result.files)} files to {out_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
