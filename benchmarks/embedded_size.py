"""Code size and stack use of the generated C on a Cortex-M4 (float, FPv4-SP, hard float).

Derives each robot into a temporary folder, cross-compiles every generated C file (model and
control) with arm-none-eabi-gcc at -O2 and at -Os with -fstack-usage, and prints text/data/bss
(from arm-none-eabi-size), each function's code size (from arm-none-eabi-nm) and stack frame
(from the .su files), and the worst frame.  A frame is the function's own: the libm functions
it calls (sinf, cosf, ...) use their own stack on top.

    python benchmarks/embedded_size.py [ROBOT.yaml ...] [--write [FILE]] [--contract fast]

Default robots: the embedded paper arm and the UR5 of the tests.  --write also writes the
figures as Markdown to FILE (default docs/figures/embedded_size.md, the one place the README
and docs/using-generated-c.md take them from).  --contract fast adds -ffp-contract=fast (the
M4F's fused multiply-add, GCC's default outside the ISO C modes; -std=c99 leaves it off).
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from talon_robotics.derive.codegen.render import write_files
from talon_robotics.derive.input.robot import DEFAULT_ROBOT, load_robot
from talon_robotics.derive.pipeline import run

CC, SIZE, NM = "arm-none-eabi-gcc", "arm-none-eabi-size", "arm-none-eabi-nm"
CORTEX_M4 = ["-mcpu=cortex-m4", "-mthumb", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard"]
STRICT = ["-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-Wdouble-promotion", "-Wconversion"]
LEVELS = ("-O2", "-Os")
ROOT = Path(__file__).resolve().parents[1]
DEFAULT_ROBOTS = (DEFAULT_ROBOT, ROOT / "tests" / "robots" / "ur5.yaml")
FIGURES = ROOT / "docs" / "figures" / "embedded_size.md"


def measure(source: Path, level: str, defines: list[str], out_dir: Path) -> dict:
    """Sections and per-function (code bytes, stack bytes, stack kind) of one object."""
    obj = out_dir / f"{source.stem}{level}.o"
    subprocess.run([CC, *CORTEX_M4, *STRICT, *defines, level, "-fstack-usage", "-c", str(source),
                    "-o", str(obj)], check=True)
    text, data, bss = subprocess.run([SIZE, str(obj)], check=True, capture_output=True,
                                     text=True).stdout.splitlines()[1].split()[:3]
    code = {}
    for line in subprocess.run([NM, "-S", str(obj)], check=True, capture_output=True, text=True).stdout.splitlines():
        parts = line.split()
        if len(parts) == 4 and parts[2] in "Tt":
            code[parts[3]] = int(parts[1], 16)
    stack = {}
    for line in obj.with_suffix(".su").read_text().splitlines():
        # file:line:column:function <TAB> bytes <TAB> static | dynamic | dynamic,bounded
        location, size, kind = line.split("\t")
        stack[location.rsplit(":", 1)[-1]] = (int(size), kind)
    return {"text": int(text), "data": int(data), "bss": int(bss), "code": code, "stack": stack}


def print_module(source: Path, prefix: str, results: dict) -> None:
    print(f"\n{source.name}")
    print(f"  {'':<24}" + "".join(f"{level:>12}" for level in LEVELS))
    for section in ("text", "data", "bss"):
        print(f"  {section:<24}" + "".join(f"{results[level][section]:>12}" for level in LEVELS))
    print(f"\n  {'function':<24}" + "".join(f"{'code ' + level:>12}{'stack ' + level:>12}" for level in LEVELS))
    names = sorted(results[LEVELS[0]]["stack"], key=lambda n: results[LEVELS[0]]["code"].get(n, 0))
    for name in names:
        row = ""
        for level in LEVELS:
            size, kind = results[level]["stack"][name]
            flag = "" if kind == "static" else "*"      # * : not a static bound
            row += f"{results[level]['code'].get(name, 0):>12}{size:>11}{flag or ' '}"
        print(f"  {name.removeprefix(prefix):<24}{row}")
    for level in LEVELS:
        name, (size, kind) = max(results[level]["stack"].items(), key=lambda item: item[1][0])
        print(f"  worst stack at {level}: {size} bytes ({kind}), {name}")


def worst_stack(result: dict, prefix: str) -> str:
    name, (size, kind) = max(result["stack"].items(), key=lambda item: item[1][0])
    return f"{size:,} (`{name.removeprefix(prefix)}`{'' if kind == 'static' else ', ' + kind})"


def markdown(compiler: str, measured: list[tuple[str, str, dict]], extra: list[str]) -> str:
    """The figures file: one summary row per module, then every function of every module."""
    lines = ["# Generated C on a Cortex-M4F: code size and stack", "",
             "Written by `python benchmarks/embedded_size.py --write`; do not edit by hand, run it again.",
             f"{compiler}, `{' '.join(CORTEX_M4)}`, float build (`-D<NAME>_USE_FLOAT`), "
             f"`{' '.join(STRICT + extra)}`. Bytes. Stack: the function's own frame (`-fstack-usage`), "
             "the libm functions it calls (`sinf`, `cosf`, ...) not included.", "",
             "| robot | module | text -O2 | text -Os | data + bss | worst stack -O2 | worst stack -Os |",
             "|---|---|---:|---:|---:|---|---|"]
    for robot, source, results in measured:
        o2, os_ = results["-O2"], results["-Os"]
        statics = {r["data"] + r["bss"] for r in (o2, os_)}
        lines.append(f"| {robot} | `{source}` | {o2['text']:,} | {os_['text']:,} | "
                     f"{' / '.join(f'{n:,}' for n in sorted(statics))} | "
                     f"{worst_stack(o2, robot + '_')} | {worst_stack(os_, robot + '_')} |")
    for robot, source, results in measured:
        lines += ["", f"## `{source}`", "", "| function | code -O2 | stack -O2 | code -Os | stack -Os |",
                  "|---|---:|---:|---:|---:|"]
        for name in sorted(results["-O2"]["stack"], key=lambda n: results["-O2"]["code"].get(n, 0)):
            cells = [f"{results[level]['code'].get(name, 0):,} | {results[level]['stack'][name][0]:,}"
                     for level in LEVELS]
            lines.append(f"| `{name.removeprefix(robot + '_')}` | {' | '.join(cells)} |")
    return "\n".join(lines) + "\n"


def write_atomically(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    staging = path.with_name(f".{path.name}.tmp")
    staging.write_text(text)
    os.replace(staging, path)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("robots", nargs="*", type=Path, default=list(DEFAULT_ROBOTS), help="robot files (YAML)")
    parser.add_argument("--write", nargs="?", type=Path, const=FIGURES, default=None, metavar="FILE",
                        help=f"also write the figures as Markdown (default {FIGURES.relative_to(ROOT)})")
    parser.add_argument("--contract", choices=("off", "fast"), default=None,
                        help="-ffp-contract for every build (default: -std=c99's, off)")
    args = parser.parse_args(argv)
    extra = [f"-ffp-contract={args.contract}"] if args.contract else []
    if shutil.which(CC) is None:
        print(f"embedded_size: {CC} is not installed (Debian: gcc-arm-none-eabi)", file=sys.stderr)
        return 2
    version = subprocess.run([CC, "-dumpversion"], capture_output=True, text=True).stdout.strip()
    compiler = f"{CC} {version}"
    print(f"float: {compiler} {' '.join(CORTEX_M4 + extra)}")
    print("code and stack in bytes; stack = the function's own frame (libm callees not included)")
    measured = []
    for path in args.robots:
        robot = load_robot(path)
        print(f"\n{robot.name} ({robot.dof} joints)")
        with tempfile.TemporaryDirectory() as tmp:
            folder = Path(tmp)
            write_files(run(robot).files, folder)
            defines = [f"-D{robot.name.upper()}_USE_FLOAT", *extra]
            for source in sorted(folder.glob("*.c")):
                results = {level: measure(source, level, defines, folder) for level in LEVELS}
                print_module(source, f"{robot.name}_", results)
                measured.append((robot.name, source.name, results))
    if args.write:
        write_atomically(args.write, markdown(compiler, measured, extra))
        print(f"\nwrote {args.write}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
