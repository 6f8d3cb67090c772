"""Controller benchmark: nanoseconds per control step of each generated controller in C
(-O2, a C loop of 10^6 steps along a Case A reference, no Python in the loop), microseconds
per step of the generated Python -- the array API `X_step` (dicts of arrays in and out) and
its kernel `X_step_flat` (plain numbers and flat tuples, what the simulation loop calls) --
and the Cortex-M4 float code size and worst stack use of the control module.

    python benchmarks/bench_control.py [ROBOT.yaml] [--steps N]
"""
from __future__ import annotations

import argparse
import importlib.util
import shutil
import subprocess
import tempfile
import timeit
from functools import partial
from pathlib import Path

import numpy as np
from talon_robotics.derive.codegen.render import write_files
from talon_robotics.derive.control import registry
from talon_robotics.derive.input.robot import DEFAULT_ROBOT, load_robot
from talon_robotics.derive.pipeline import run

LAWS = tuple(entry.name for entry in registry.laws())

HARNESS = r"""
#include <math.h>
#include <stdio.h>
#include <time.h>
#include "{name}_control.h"

/* a Case A-like reference and a measurement lagging it, at time t */
static void reference(double t, double *q, double *dq, double *qr, double *dqr, double *ddqr) {{
    int i;
    for (i = 0; i < {n}; ++i) {{
        qr[i] = sin(3.14159 * t + i); dqr[i] = 3.14159 * cos(3.14159 * t + i);
        ddqr[i] = -9.8696 * qr[i];
        q[i] = qr[i] - 0.01 * cos(7.0 * t); dq[i] = dqr[i] + 0.07 * sin(7.0 * t);
    }}
}}

static double now(void) {{
    struct timespec t; clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}}

int main(void) {{
    long steps = {steps};
    double sink = 0.0;
{bodies}
    printf("sink %g\n", sink);
    return 0;
}}
"""

BODY = r"""
    {{
        {name}_{law}_params p;
        {name}_{law}_state s;
        double q[{n}], dq[{n}], qr[{n}], dqr[{n}], ddqr[{n}], tau[{n}];
        int i;
        for (i = 0; i < {n}; ++i) {{ q[i] = 0.05; dq[i] = 0.0; }}
        {name}_{law}_init(&p);
        {name}_{law}_reset(&p, q, dq, &s);
        double t0 = now();
        for (long k = 0; k < steps; ++k) {{
            double t = (double)k * p.dt;
            reference(t, q, dq, qr, dqr, ddqr);
            {name}_{law}_step(&p, &s, t, q, dq, qr, dqr, ddqr, tau);
            sink += tau[0];
        }}
        double t1 = now();
        /* the same loop without the step: the reference's own cost, subtracted */
        for (long k = 0; k < steps; ++k) {{
            double t = (double)k * p.dt;
            reference(t, q, dq, qr, dqr, ddqr);
            sink += q[0] + dq[0] + ddqr[0];
        }}
        double t2 = now();
        printf("{law} %.1f\n", ((t1 - t0) - (t2 - t1)) * 1e9 / (double)steps);
    }}
"""


def c_ns_per_step(name: str, n: int, folder: Path, steps: int) -> dict:
    bodies = "".join(BODY.format(name=name, law=law, n=n) for law in LAWS)
    (folder / "bench_control.c").write_text(HARNESS.format(name=name, n=n, steps=steps, bodies=bodies))
    exe = folder / "bench_control"
    subprocess.run(["gcc", "-O2", "-std=c99", "-D_POSIX_C_SOURCE=199309L", f"-I{folder}",
                    str(folder / "bench_control.c"), str(folder / f"{name}_control.c"), "-o", str(exe), "-lm"],
                   check=True, capture_output=True)
    out = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout
    return {parts[0]: float(parts[1]) for parts in (line.split() for line in out.splitlines()) if parts[0] in LAWS}


def python_us_per_step(name: str, n: int, folder: Path) -> dict:
    spec = importlib.util.spec_from_file_location("bench_control", folder / f"{name}_control.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    q, dq = np.full(n, 0.05), np.zeros(n)
    qr, dqr, ddqr = np.full(n, 0.06), np.full(n, 0.1), np.full(n, -0.5)
    measured = [*q.tolist(), *dq.tolist(), *qr.tolist(), *dqr.tolist(), *ddqr.tolist()]
    timings = {}
    for law in LAWS:
        params = getattr(module, f"{law}_init")()
        state = getattr(module, f"{law}_reset")(params, q, dq)
        step, flat = getattr(module, f"{law}_step"), getattr(module, f"{law}_step_flat")
        flat_params = tuple(float(x) for value in params.values() for x in np.ravel(value))
        flat_state = getattr(module, f"{law}_reset_flat")(flat_params, *q.tolist(), *dq.tolist())
        number = 500
        # the best of 5: the first repeats of a process run slower on this machine (warm-up)
        array_api = min(timeit.repeat(partial(step, params, state, 0.0, q, dq, qr, dqr, ddqr), number=number, repeat=5))
        kernel = min(timeit.repeat(partial(flat, flat_params, flat_state, 0.0, *measured), number=number, repeat=5))
        timings[law] = (array_api / number * 1e6, kernel / number * 1e6)
    return timings


def cortex_m4(name: str, folder: Path) -> tuple[int, int] | None:
    if shutil.which("arm-none-eabi-gcc") is None:
        return None
    obj = folder / "control_m4.o"
    subprocess.run(["arm-none-eabi-gcc", "-mcpu=cortex-m4", "-mthumb", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard",
                    "-O2", "-std=c99", f"-D{name.upper()}_USE_FLOAT", "-fstack-usage", "-c",
                    str(folder / f"{name}_control.c"), "-o", str(obj)], check=True, capture_output=True, cwd=folder)
    size = subprocess.run(["arm-none-eabi-size", str(obj)], check=True, capture_output=True, text=True).stdout
    text = int(size.splitlines()[1].split()[0])
    stack = max(int(line.split()[-2]) for line in (folder / "control_m4.su").read_text().splitlines())
    return text, stack


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("robot", nargs="?", type=Path, default=DEFAULT_ROBOT)
    parser.add_argument("--steps", type=int, default=1_000_000)
    args = parser.parse_args()
    robot = load_robot(args.robot)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        write_files(run(robot).files, folder)
        c = c_ns_per_step(robot.name, robot.dof, folder, args.steps)
        py = python_us_per_step(robot.name, robot.dof, folder)
        m4 = cortex_m4(robot.name, folder)
    print(f"{robot.name}: {args.steps:,} C steps per controller (host, -O2, double)")
    print(f"{'controller':<16} {'C ns/step':>10} {'Python us/step: X_step':>23} {'X_step_flat':>12}")
    for law in LAWS:
        print(f"{law:<16} {c[law]:>10.1f} {py[law][0]:>23.1f} {py[law][1]:>12.2f}")
    if m4:
        print(f"Cortex-M4F float control module: text {m4[0]} B, worst stack {m4[1]} B (-O2)")


if __name__ == "__main__":
    main()
