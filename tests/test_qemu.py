"""Embedded proof: the paper arm's model and BFASMC-NN step, cross-compiled in float for a
Cortex-M4F (QEMU mps2-an386), print the same torques as the host float build."""
import subprocess

import numpy as np
import pytest
from support.embedded import firmware, qemu
from talon_robotics.derive.input.robot import DEFAULT_ROBOT

pytestmark = pytest.mark.skipif(bool(qemu.available()), reason=f"missing: {qemu.available()} "
                                "(Debian gcc-arm-none-eabi, libnewlib-arm-none-eabi, qemu-system-arm)")

# newlib's and glibc's sinf/cosf/expf/tanhf/powf may differ by an ulp or two; a
# float32 ulp is 1.2e-7 relative, and the step's longest dependency chain amplifies such a
# difference by at most a few hundred (observed: see the assertion message). 1e-4 of the
# torque scale (2 N m limit) is far above that and far below any real defect.
TOLERANCE = 1e-4


def test_cortex_m4_matches_host_float(generated_robots, tmp_path):
    generated = generated_robots(DEFAULT_ROBOT)
    main = firmware.write_main(tmp_path)
    sources = [main, generated.folder / "paper_arm_model.c", generated.folder / "paper_arm_control.c"]
    elf = qemu.build(sources, [generated.folder], tmp_path / "firmware.elf", ["-DPAPER_ARM_USE_FLOAT"])
    target = firmware.parse(qemu.run(elf))
    host_exe = tmp_path / "host"
    subprocess.run(["gcc", *qemu.COMMON, "-DPAPER_ARM_USE_FLOAT", f"-I{generated.folder}",
                    *map(str, sources), "-lm", "-o", str(host_exe)], check=True, capture_output=True)
    host = firmware.parse(subprocess.run([str(host_exe)], check=True, capture_output=True, text=True).stdout)
    assert target.shape == host.shape == (40, 4)
    assert np.all(np.isfinite(target))
    scale = np.maximum(np.abs(host).max(axis=0), 1.0)
    worst = float(np.max(np.abs(target - host) / scale))
    assert worst <= TOLERANCE, f"Cortex-M4 vs host float: worst scaled difference {worst:.2e}"
