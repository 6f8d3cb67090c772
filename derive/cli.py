"""The `derive` command: robot file in, generated C, Python and CasADi code out."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import __version__
from .codegen.render import write_files
from .input.robot import EMBEDDED_ROBOTS, RobotFileError, load_robot
from .pipeline import run


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="derive",
        description="Derive a robot's kinematics, dynamics and controllers symbolically and "
                    "write them as C, Python and CasADi code.")
    embedded = ", ".join(p.name for p in EMBEDDED_ROBOTS)
    p.add_argument("robots", nargs="*", type=Path, metavar="ROBOT.yaml",
                   help=f"robot files (YAML). Default: the embedded paper arm ({embedded})")
    p.add_argument("--out", type=Path, default=None,
                   help="output folder, for a single robot (default: generated/<name>/ under "
                        "the current folder)")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
    p.add_argument("--version", action="version", version=f"derive {__version__}")
    return p


def main(argv: list[str] | None = None) -> int:
    cli = parser()
    args = cli.parse_args(argv)
    paths = args.robots or list(EMBEDDED_ROBOTS)
    if args.out and len(paths) > 1:
        cli.error("--out needs exactly one robot file")
    say = (lambda *a: None) if args.quiet else (lambda *a: print(*a, flush=True))
    try:   # every file is validated before anything is written
        robots = [load_robot(path) for path in paths]
    except RobotFileError as error:
        print(f"derive: error: {error}", file=sys.stderr)
        return 2
    for path, robot in zip(paths, robots):
        out_dir = args.out or Path("generated") / robot.name
        try:
            derive_one(path, robot, out_dir, say)
        except OSError as error:
            print(f"derive: error: cannot write {out_dir}: {error.strerror or error}", file=sys.stderr)
            return 1
    return 0


def derive_one(path: Path, robot, out_dir: Path, say) -> None:
    say(f"derive: {robot.name} ({robot.dof} joints, {robot.dh} DH) from {path}")
    result = run(robot, progress=lambda message: say(f"  ... {message}"))
    write_files(result.files, out_dir)
    for program in result.programs + result.control_programs:
        ops = program.ops
        say(f"  {program.spec.name:<24} {ops['total']:>6} ops  ({ops['mul']} mul, {ops['add']} add, "
            f"{ops['div']} div, {ops['trig']} trig, {ops['sqrt'] + ops['other']} other)")
    say(f"  derived in {result.seconds['total']:.2f} s; wrote {len(result.files)} files to {out_dir}")


if __name__ == "__main__":
    sys.exit(main())
