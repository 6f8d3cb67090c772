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
# torque scale (2 N m limit) is far above that and far below any real defect.  Observed
# since the float build's own sin/cos/exp/tanh: 0 with contraction off (bit-identical; powf
# and sqrtf agree on these inputs), 1.8e-5 with the M4F's fused multiply-add.
TOLERANCE = 1e-4
FLIGHT_TOLERANCE = 1e-5


@pytest.mark.parametrize("contract", qemu.CONTRACTIONS)
def test_cortex_m4_matches_host_float(generated_robots, tmp_path, contract):
    """Both target builds against the host's (contraction off): with -ffp-contract=fast the
    M4F fuses a*b + c into VFMA (one rounding instead of two), which moves the torques by
    rounding only, inside the same tolerance."""
    generated = generated_robots(DEFAULT_ROBOT)
    main = firmware.write_main(tmp_path)
    sources = [main, generated.folder / "paper_arm_model.c", generated.folder / "paper_arm_control.c"]
    elf = qemu.build(sources, [generated.folder], tmp_path / "firmware.elf", ["-DPAPER_ARM_USE_FLOAT"],
                     contract=contract)
    target = firmware.parse(qemu.run(elf))
    host_exe = tmp_path / "host"
    subprocess.run(["gcc", *qemu.COMMON, "-DPAPER_ARM_USE_FLOAT", f"-I{generated.folder}",
                    *map(str, sources), "-lm", "-o", str(host_exe)], check=True, capture_output=True)
    host = firmware.parse(subprocess.run([str(host_exe)], check=True, capture_output=True, text=True).stdout)
    assert target.shape == host.shape == (40, 4)
    assert np.all(np.isfinite(target))
    scale = np.maximum(np.abs(host).max(axis=0), 1.0)
    worst = float(np.max(np.abs(target - host) / scale))
    assert worst <= TOLERANCE, f"Cortex-M4 ({contract}) vs host float: worst scaled difference {worst:.2e}"


def test_flight_step_on_cortex_m4_matches_host_float(tmp_path):
    """paper_drone_arm's flight controller (the checked-in C, fresh by test_flight_control.py)
    on the M4 prints the host float build's thrusts, to the same float tolerance."""
    from support.embedded import flight_firmware
    from support.harness import ROOT
    folder = ROOT / "generated" / "paper_drone_arm"
    sources = [flight_firmware.write_main(tmp_path), folder / "paper_drone_arm_flight_control.c"]
    define = ["-DPAPER_DRONE_ARM_USE_FLOAT"]
    target = firmware.parse(qemu.run(qemu.build(sources, [folder], tmp_path / "flight.elf", define)))
    host_exe = tmp_path / "flight_host"
    subprocess.run(["gcc", *qemu.COMMON, *define, f"-I{folder}", *map(str, sources), "-lm", "-o", str(host_exe)],
                   check=True, capture_output=True)
    host = firmware.parse(subprocess.run([str(host_exe)], check=True, capture_output=True, text=True).stdout)
    assert target.shape == host.shape == (40, 4)
    assert np.all(np.isfinite(target)) and np.ptp(host, axis=0).max() > 1.0   # the thrusts move
    # observed 1.9e-6 N on thrusts up to 10 N (newlib's sinf/cosf against glibc's): the step
    # has no exp or pow, so 1e-5 of the thrust scale is the float test's bound
    scale = np.maximum(np.abs(host).max(axis=0), 1.0)
    worst = float(np.max(np.abs(target - host) / scale))
    assert worst <= FLIGHT_TOLERANCE, f"Cortex-M4 vs host float: worst scaled difference {worst:.2e}"


def test_flight_step_float_build_never_uses_double_on_cortex_m4(tmp_path):
    """The M4F has a single-precision FPU: a double operation would be a soft-float call."""
    from support.harness import ROOT
    source = ROOT / "generated" / "paper_drone_arm" / "paper_drone_arm_flight_control.c"
    obj = tmp_path / "flight.o"
    subprocess.run(["arm-none-eabi-gcc", *qemu.CPU_FLAGS, *qemu.COMMON, "-Wdouble-promotion", "-Werror",
                    "-DPAPER_DRONE_ARM_USE_FLOAT", "-c", str(source), "-o", str(obj)], check=True, capture_output=True)
    undefined = subprocess.run(["arm-none-eabi-nm", "-u", str(obj)], check=True, capture_output=True,
                               text=True).stdout.split()
    assert sorted(u for u in undefined if u != "U") == ["cosf", "fmaxf", "fminf", "sinf", "sqrtf"]
