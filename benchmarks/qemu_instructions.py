"""Instructions per control step on a Cortex-M4F (QEMU mps2-an386, float build): each model
function of the paper arm alone, each control law's step plus the forward dynamics (BFASMC-NN's
is the issue's figure, in the reaching phase on these inputs), and the flight controller's step
of the paper's drone arm (geometric SE(3) control and allocation).  QEMU is not
cycle-accurate, but its count of executed instructions is deterministic, so it serves as a
regression figure.  Each count is printed twice: built with -ffp-contract=off (the float
tests' build, which rounds as the host does) and with -ffp-contract=fast (the M4F's VFMA.F32,
GCC's default outside the ISO C modes); tests/test_qemu.py checks both builds' torques.

    python benchmarks/qemu_instructions.py
"""
from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from support.embedded import firmware, flight_firmware, qemu  # noqa: E402
from talon_robotics.derive.codegen.render import render_module, write_files  # noqa: E402
from talon_robotics.derive.control import registry  # noqa: E402
from talon_robotics.derive.control.flight import flight_module  # noqa: E402
from talon_robotics.derive.input.robot import DEFAULT_ROBOT, load_robot  # noqa: E402
from talon_robotics.derive.pipeline import run  # noqa: E402

SINGLE = r"""
#include "paper_arm_model.h"
__attribute__((noinline)) void talon_step_begin(void) { __asm__ volatile (""); }
__attribute__((noinline)) void talon_step_end(void) { __asm__ volatile (""); }
int main(void)
{
    volatile paper_arm_real q[2] = {0.3F, 0.7F}, dq[2] = {0.2F, -0.4F}, u[2] = {0.5F, -0.1F};
    paper_arm_real qq[2] = {q[0], q[1]}, dd[2] = {dq[0], dq[1]}, uu[2] = {u[0], u[1]}, out[16];
    int k;
    for (k = 0; k < 3; ++k) {
        talon_step_begin();
        FUNCTION;
        talon_step_end();
    }
    {
        volatile paper_arm_real sink = out[0];   /* keeps the calls */
        (void)sink;
    }
    return 0;
}
"""
DRONE_ARM = DEFAULT_ROBOT.with_name("paper_drone_arm.yaml")
LAWS = [entry.name for entry in registry.laws()]
CALLS = {"mass_matrix": "paper_arm_mass_matrix(qq, out)",
         "gravity_torque": "paper_arm_gravity_torque(qq, out)",
         "inverse_dynamics": "paper_arm_inverse_dynamics(qq, dd, uu, out)",
         "forward_dynamics": "paper_arm_forward_dynamics(qq, dd, uu, out)"}


def count(elf: Path, folder: Path) -> int:
    trace = folder / "trace.log"
    qemu.run(elf, trace)
    counts = qemu.instructions_between(trace, qemu.symbol_address(elf, "talon_step_begin"),
                                       qemu.symbol_address(elf, "talon_step_end"))
    return int(np.median(counts[1:] if len(counts) > 1 else counts))


def counts(sources: list[Path], folder: Path, name: str, defines: list[str]) -> str:
    """The median count with contraction off and with the M4F's fused multiply-add, as columns."""
    cells = []
    for contract in qemu.CONTRACTIONS:
        elf = qemu.build(sources, [folder], folder / f"{name}_{contract}.elf", defines, contract=contract)
        cells.append(f"{count(elf, folder):>8}")
    return " ".join(cells)


def main() -> None:
    if qemu.available():
        sys.exit(f"missing: {qemu.available()}")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        write_files(run(load_robot(DEFAULT_ROBOT)).files, folder)
        define = ["-DPAPER_ARM_USE_FLOAT"]
        header = " ".join(f"{c:>8}" for c in qemu.CONTRACTIONS)
        print("paper arm, float, Cortex-M4F (QEMU mps2-an386), instructions per call (median), with")
        print("-ffp-contract=off (the float tests' build) and =fast (the M4F's VFMA, GCC's GNU C default)")
        print(f"  {'':<40} {header}")
        for name, call in CALLS.items():
            main_c = folder / f"{name}.c"
            main_c.write_text(SINGLE.replace("FUNCTION", call))
            print(f"  {name:<40} {counts([main_c, folder / 'paper_arm_model.c'], folder, name, define)}")
        print("each law's step plus forward_dynamics, on the embedded proof's inputs (tests/test_qemu.py)")
        for law in LAWS:
            main_c = firmware.write_main(folder, steps=6, law=law)
            sources = [main_c, folder / "paper_arm_model.c", folder / "paper_arm_control.c"]
            print(f"  {law + '_step + forward_dynamics':<40} {counts(sources, folder, law, define)}")
        drone = load_robot(DRONE_ARM)
        write_files(render_module(flight_module(drone), drone.source, drone.source_sha256), folder)
        sources = [flight_firmware.write_main(folder, steps=6), folder / "paper_drone_arm_flight_control.c"]
        print("paper drone arm, float, the same target")
        print(f"  {'flight_step (SE(3) + allocation)':<40} "
              f"{counts(sources, folder, 'flight', ['-DPAPER_DRONE_ARM_USE_FLOAT'])}")


if __name__ == "__main__":
    main()
