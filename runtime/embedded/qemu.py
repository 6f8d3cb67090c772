"""Build and run firmware on QEMU's mps2-an386 (Cortex-M4F): shared by the cycle budget of
`simulate` (runtime/embedded/cycles.py), tests/test_qemu.py and benchmarks/qemu_instructions.py
(through tests/support/embedded/qemu.py).  Output comes through semihosting; instruction counts
come from QEMU's per-instruction execution log (deterministic, unlike its timing)."""
from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

HERE = Path(__file__).resolve().parent
CPU_FLAGS = ["-mcpu=cortex-m4", "-mthumb", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard"]
# -ffp-contract=off on both sides: the M4's fused multiply-add would otherwise change the
# rounding and the comparison with the host would measure the compiler, not the code.
COMMON = ["-std=c99", "-O2", "-ffp-contract=off"]
# What a target build may contract a*b + c into: "off" (COMMON's, the default here), or
# "fast", the M4F's VFMA.F32, which is what GCC does by default outside the ISO C modes
# (-std=gnu11, as vendor IDEs build): fewer instructions and roundings, torques that differ
# from the host float build's by rounding only (tests/test_qemu.py).
CONTRACTIONS = ("off", "fast")


def available() -> str:
    """Empty when the toolchain and QEMU are present, else what is missing."""
    missing = [tool for tool in ("arm-none-eabi-gcc", "qemu-system-arm") if shutil.which(tool) is None]
    return ", ".join(missing)


def build(sources: list[Path], include: list[Path], output: Path, defines=(), contract: str = "off") -> Path:
    if contract not in CONTRACTIONS:
        raise ValueError(f"contract must be one of {CONTRACTIONS}, not {contract!r}")
    flags = [flag for flag in COMMON if not flag.startswith("-ffp-contract=")] + [f"-ffp-contract={contract}"]
    command = ["arm-none-eabi-gcc", *CPU_FLAGS, *flags, *defines, "--specs=rdimon.specs",
               "-nostartfiles", "-T", str(HERE / "mps2.ld"), *[f"-I{p}" for p in include],
               str(HERE / "startup.c"), *map(str, sources), "-lm", "-o", str(output)]
    subprocess.run(command, check=True, capture_output=True, text=True)
    return output


def run(elf: Path, trace: Path | None = None, timeout: float = 120) -> str:
    command = ["qemu-system-arm", "-M", "mps2-an386", "-nographic", "-monitor", "none",
               "-semihosting-config", "enable=on,target=native", "-kernel", str(elf)]
    if trace is not None:
        command += ["-singlestep", "-d", "exec,nochain", "-D", str(trace)]
    completed = subprocess.run(command, capture_output=True, text=True, timeout=timeout,
                               stdin=subprocess.DEVNULL)
    if completed.returncode != 0:
        raise RuntimeError(f"QEMU exited {completed.returncode}: {completed.stderr}")
    return completed.stdout


def symbol_address(elf: Path, name: str) -> int:
    out = subprocess.run(["arm-none-eabi-nm", str(elf)], check=True, capture_output=True, text=True).stdout
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[2] == name:
            return int(parts[0], 16) & ~1
    raise KeyError(name)


def executed_between(trace: Path, begin: int, end: int) -> list[list[int]]:
    """The executed instructions' addresses from each entry of `begin` to the next entry of
    `end` (`begin` included, `end` not): one list per entry."""
    spans, current = [], None
    pattern = re.compile(r"\[[0-9a-f]+/([0-9a-f]+)/")
    with open(trace) as log:
        for line in log:
            match = pattern.search(line)
            if not match:
                continue
            pc = int(match.group(1), 16)
            if pc == begin:
                current = []
            elif pc == end and current is not None:
                spans.append(current)
                current = None
            if current is not None:
                current.append(pc)
    return spans


def instructions_between(trace: Path, begin: int, end: int) -> list[int]:
    """Executed instructions from each entry of `begin` to the next entry of `end`."""
    return [len(span) for span in executed_between(trace, begin, end)]
