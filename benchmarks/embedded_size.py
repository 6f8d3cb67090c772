"""Code size and stack use of a generated model on a Cortex-M4 (float, FPv4-SP, hard float).

Derives the robot into a temporary folder, cross-compiles every generated C file with
arm-none-eabi-gcc at -O2 and at -Os with -fstack-usage, and prints text/data/bss (from
arm-none-eabi-size), each function's code size (from arm-none-eabi-nm) and stack frame (from
the .su files), and the worst frame.  A frame is the function's own: the libm functions it
calls (sinf, cosf, ...) use their own stack on top.

    python benchmarks/embedded_size.py [ROBOT.yaml]      (default: the embedded paper arm)
"""
from __future__ import annotations

import argparse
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


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("robot", nargs="?", type=Path, default=DEFAULT_ROBOT, help="robot file (YAML)")
    args = parser.parse_args(argv)
    if shutil.which(CC) is None:
        print(f"embedded_size: {CC} is not installed (Debian: gcc-arm-none-eabi)", file=sys.stderr)
        return 2
    robot = load_robot(args.robot)
    version = subprocess.run([CC, "-dumpversion"], capture_output=True, text=True).stdout.strip()
    print(f"{robot.name} ({robot.dof} joints), float: {CC} {version} {' '.join(CORTEX_M4)}")
    print("code and stack in bytes; stack = the function's own frame (libm callees not included)")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        write_files(run(robot).files, folder)
        defines = [f"-D{robot.name.upper()}_USE_FLOAT"]
        for source in sorted(folder.glob("*.c")):
            results = {level: measure(source, level, defines, folder) for level in LEVELS}
            print_module(source, f"{robot.name}_", results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
