"""Generated-code benchmark: for each model function of a robot, the operation count, the
nanoseconds per call of Talon's generated C and of CasADi's generated C of the same
functions (both -O2, a C loop of >= 10^6 calls over 64 pre-drawn random inputs, no Python in
the loop; the two alternate five times and the best of each is kept), and the microseconds per call of the generated Python, all in one run.

    python benchmarks/bench_codegen.py [ROBOT.yaml ...] [--calls N]
"""
from __future__ import annotations

import argparse
import importlib.util
import subprocess
import tempfile
import timeit
from pathlib import Path

import casadi as ca
import numpy as np
from talon_robotics.derive.codegen.casadi import model_functions
from talon_robotics.derive.codegen.render import write_files
from talon_robotics.derive.input.robot import DEFAULT_ROBOT, load_robot
from talon_robotics.derive.pipeline import run

ROOT = Path(__file__).resolve().parent.parent
DEFAULT = [DEFAULT_ROBOT, ROOT / "tests" / "robots" / "ur5.yaml"]
FUNCTIONS = ["mass_matrix", "coriolis_matrix", "gravity_torque", "inverse_dynamics",
             "forward_dynamics", "end_effector_pose", "jacobian"]
SAMPLES = 64

HARNESS = r"""
#include <stdio.h>
#include <time.h>
#include "{name}_model.h"
#include "casadi_model.h"

static double now(void) {{
    struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}}

static double inputs[{samples}][3][{n}];
static double sink;

int main(void) {{
    long calls = {calls};
    unsigned long state = 12345u;
    for (int s = 0; s < {samples}; ++s)
        for (int a = 0; a < 3; ++a)
            for (int i = 0; i < {n}; ++i) {{
                state = state * 6364136223846793005ul + 1442695040888963407ul;
                inputs[s][a][i] = (double)(state >> 11) / 9007199254740992.0 * 2.0 - 1.0;
            }}
    double out[64], w[{work}];
    casadi_int iw[{iwork}];
    const double *arg[8];
    double *res[8];
    (void)iw; (void)w; (void)arg; (void)res;
{bodies}
    printf("sink %g\n", sink);
    return 0;
}}
"""

BODY = r"""
    {{
        double best_talon = 1e30, best_casadi = 1e30;
        for (int rep = 0; rep < 5; ++rep) {{     /* alternate, keep the best of five */
            double t0 = now();
            for (long k = 0; k < calls; ++k) {{
                const double (*x)[{n}] = inputs[k & {mask}];
                {name}_{function}({talon_args}out);
                sink += out[0];
            }}
            double t1 = now();
            for (long k = 0; k < calls; ++k) {{
                const double (*x)[{n}] = inputs[k & {mask}];
                {arg_setup}
                res[0] = out;
                casadi_{function}(arg, res, iw, w, 0);
                sink += out[0];
            }}
            double t2 = now();
            if (t1 - t0 < best_talon) best_talon = t1 - t0;
            if (t2 - t1 < best_casadi) best_casadi = t2 - t1;
        }}
        printf("%s %.2f %.2f\n", "{function}", best_talon * 1e9 / (double)calls, best_casadi * 1e9 / (double)calls);
    }}
"""


def c_timings(result, folder: Path, calls: int) -> dict:
    """{function: (talon ns, casadi ns)} from one compiled harness."""
    name, n = result.robot.name, result.robot.dof
    specs = {p.spec.name: p.spec for p in result.programs}
    functions = {f.name()[len(name) + 1:]: f for f in model_functions(name, result.programs)}
    generator = ca.CodeGenerator("casadi_model.c", {"with_header": True, "casadi_real": "double"})
    renamed = {}
    for fname in FUNCTIONS:
        renamed[fname] = functions[fname].expand() if functions[fname].is_a("MXFunction") else functions[fname]
        generator.add(ca.Function(f"casadi_{fname}", renamed[fname].sx_in(), renamed[fname].call(renamed[fname].sx_in())))
    generator.generate(str(folder) + "/")
    work = max(f.sz_w() for f in renamed.values()) + 1
    iwork = max(f.sz_iw() for f in renamed.values()) + 1
    bodies = []
    for fname in FUNCTIONS:
        k = len(specs[fname].inputs)
        bodies.append(BODY.format(
            n=n, mask=SAMPLES - 1, name=name, function=fname,
            talon_args="".join(f"x[{a}], " for a in range(k)),
            arg_setup=" ".join(f"arg[{a}] = x[{a}];" for a in range(k))))
    source = folder / "bench.c"
    source.write_text(HARNESS.format(name=name, n=n, samples=SAMPLES, calls=calls, work=work,
                                     iwork=iwork, bodies="".join(bodies)))
    exe = folder / "bench"
    subprocess.run(["gcc", "-O2", "-std=c99", "-D_POSIX_C_SOURCE=199309L", "-I", str(folder),
                    str(source), str(folder / f"{name}_model.c"), str(folder / "casadi_model.c"),
                    "-o", str(exe), "-lm"], check=True, capture_output=True)
    lines = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout.splitlines()
    return {parts[0]: (float(parts[1]), float(parts[2])) for parts in (l.split() for l in lines) if len(parts) == 3}


def python_timings(folder: Path, result) -> dict:
    spec = importlib.util.spec_from_file_location("bench_model", folder / f"{result.robot.name}_model.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    rng = np.random.default_rng(0)
    n = result.robot.dof
    specs = {p.spec.name: p.spec for p in result.programs}
    timings = {}
    for fname in FUNCTIONS:
        args = [rng.uniform(-1, 1, n) for _ in specs[fname].inputs]
        function = getattr(module, fname)
        number = 2000
        timings[fname] = min(timeit.repeat(lambda: function(*args), number=number, repeat=3)) / number * 1e6
    return timings


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("robots", nargs="*", type=Path)
    parser.add_argument("--calls", type=int, default=1_000_000)
    args = parser.parse_args()
    for path in args.robots or DEFAULT:
        robot = load_robot(path)
        result = run(robot)
        with tempfile.TemporaryDirectory() as tmp:
            folder = Path(tmp)
            write_files(result.files, folder)
            c = c_timings(result, folder, args.calls)
            py = python_timings(folder, result)
        ops = {p.spec.name: p.ops["total"] for p in result.programs}
        print(f"\n{robot.name} ({robot.dof} joints), best of 5 x {args.calls:,} calls per C function")
        print(f"{'function':<20} {'ops':>6} {'Talon C ns':>11} {'CasADi C ns':>12} {'ratio':>6} {'Python us':>10}")
        for fname in FUNCTIONS:
            talon, casadi_ns = c[fname]
            print(f"{fname:<20} {ops[fname]:>6} {talon:>11.1f} {casadi_ns:>12.1f} {talon / casadi_ns:>6.2f} {py[fname]:>10.2f}")


if __name__ == "__main__":
    main()
