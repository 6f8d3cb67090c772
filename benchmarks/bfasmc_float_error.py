"""Float against double for the generated BFASMC-NN step of the paper arm, on the host.

Builds generated/paper_arm/paper_arm_control.c twice (double, and -DPAPER_ARM_USE_FLOAT) with
the embedded proof's flags, runs one step from each of SAMPLES pseudo-random states (errors
near and far from the RBF centres, weight columns of norm 9.99 against w_max = 10, k_hat in
[0, 1]) and prints the largest and the 99th-percentile |float - double| of the torque and of
Gamma_hat.  --against REV does the same for the generated C of a git revision (for example
the commit before the RBF layer changed), so that both are measured in the same run.
--fused adds a row for the float build with fused multiply-add (-mfma -ffp-contract=fast, as
an M4F build with GCC's GNU C default contracts into VFMA), against the same unfused double.

    python benchmarks/bfasmc_float_error.py [--against REV] [--fused]
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
FLAGS = ["-std=c99", "-O2", "-ffp-contract=off"]
SAMPLES = 4000
FILES = ("paper_arm_control.c", "paper_arm_control.h")

MAIN = r"""
#include <stdio.h>
#include <math.h>
#include "paper_arm_control.h"
static unsigned long long seed = 88172645463325252ULL;
static double uniform(void)          /* xorshift64, in [-1, 1) */
{
    seed ^= seed << 13; seed ^= seed >> 7; seed ^= seed << 17;
    return (double)(seed >> 11) / 4503599627370496.0 - 1.0;
}
int main(void)
{
    paper_arm_bfasmc_nn_params p;
    paper_arm_bfasmc_nn_state s;
    paper_arm_real tau[2];
    int k, j, i;
    paper_arm_bfasmc_nn_init(&p);
    for (k = 0; k < SAMPLES; ++k) {
        paper_arm_real q[2], dq[2], qr[2], dqr[2], ddqr[2];
        double spread = (k % 4 == 0) ? 2.0 : 0.1, norm[2] = {0.0, 0.0};
        for (i = 0; i < 2; ++i) {
            q[i] = (paper_arm_real)uniform();
            dq[i] = (paper_arm_real)(2.0 * uniform());
            qr[i] = (paper_arm_real)(q[i] + spread * uniform());
            dqr[i] = (paper_arm_real)(dq[i] + 3.0 * spread * uniform());
            ddqr[i] = (paper_arm_real)(5.0 * uniform());
        }
        paper_arm_bfasmc_nn_reset(&p, q, dq, &s);
        for (j = 0; j < 20; ++j)
            for (i = 0; i < 2; ++i) {
                s.W[j][i] = (paper_arm_real)uniform();
                norm[i] += (double)s.W[j][i] * (double)s.W[j][i];
            }
        for (j = 0; j < 20; ++j)
            for (i = 0; i < 2; ++i)
                s.W[j][i] = (paper_arm_real)((double)s.W[j][i] * 9.99 / sqrt(norm[i]));
        for (i = 0; i < 2; ++i)
            s.k_hat[i] = (paper_arm_real)(0.5 + 0.5 * uniform());
        paper_arm_bfasmc_nn_step(&p, &s, (paper_arm_real)0.1, q, dq, qr, dqr, ddqr, tau);
        printf("%.17g %.17g %.17g %.17g\n", (double)tau[0], (double)tau[1],
               (double)s.gamma_hat[0], (double)s.gamma_hat[1]);
    }
    return 0;
}
"""


FUSED = ["-mfma", "-ffp-contract=fast"]       # after FLAGS: the later -ffp-contract wins


def run(folder: Path, single: bool, extra=()) -> np.ndarray:
    exe = folder / ("float" if single else "double")
    define = ["-DPAPER_ARM_USE_FLOAT"] if single else []
    subprocess.run(["gcc", *FLAGS, *extra, *define, f"-DSAMPLES={SAMPLES}", f"-I{folder}", str(folder / "main.c"),
                    str(folder / "paper_arm_control.c"), "-lm", "-o", str(exe)], check=True)
    out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    return np.array([[float(x) for x in line.split()] for line in out.splitlines()])


def measure(folder: Path, float_flags=()) -> dict:
    (folder / "main.c").write_text(MAIN)
    difference = np.abs(run(folder, True, float_flags) - run(folder, False))
    return {name: (difference[:, cols].max(), np.percentile(difference[:, cols], 99))
            for name, cols in (("tau", slice(0, 2)), ("gamma_hat", slice(2, 4)))}


def from_git(revision: str, folder: Path) -> Path:
    for name in FILES:
        text = subprocess.run(["git", "-C", str(ROOT), "show", f"{revision}:generated/paper_arm/{name}"],
                              check=True, capture_output=True, text=True).stdout
        (folder / name).write_text(text)
    return folder


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--against", metavar="REV", help="also measure generated/paper_arm of this git revision")
    parser.add_argument("--fused", action="store_true", help="also this tree's float build with fused multiply-add")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        now = Path(tmp) / "now"
        now.mkdir()
        for name in FILES:
            (now / name).write_text((ROOT / "generated" / "paper_arm" / name).read_text())
        builds = {"this tree": (now, ())}
        if args.fused:
            builds["this tree, float fused"] = (now, FUSED)
        if args.against:
            old = Path(tmp) / "old"
            old.mkdir()
            builds[args.against] = (from_git(args.against, old), ())
        print(f"BFASMC-NN step, paper arm, host gcc {' '.join(FLAGS)}, {SAMPLES} states: |float - double| [N m]")
        for label, (folder, float_flags) in builds.items():
            figures = measure(folder, float_flags)
            print(f"  {label:<22} " + "   ".join(f"{name} max {worst:.2e} p99 {p99:.2e}"
                                                for name, (worst, p99) in figures.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
