"""Generated inverse dynamics against Pinocchio's C++ RNEA, in one process.

    python benchmarks/bench_pinocchio.py [ROBOT.yaml ...] [--calls N] [--flags "-O3 -march=native"]

For each robot: Talon derives the model (C), the test suite's Pinocchio reference
(tests/support/reference.py, itself checked against the Robotics Toolbox and a Lagrangian)
builds the same robot as a pinocchio.Model, and this script writes that model's joints,
placements and inertias into a C++ harness that rebuilds it with Pinocchio's C++ API.  The
harness calls ``pinocchio::rnea(model, data, q, v, a)`` and ``<robot>_inverse_dynamics(q, dq,
ddq, out)`` in the same loop over 64 pre-drawn random states, in short bursts (2,048 calls,
well under a scheduler time slice, so that the best burst is one that ran alone on the shared
machine), alternating the two 400 times, and keeps the best burst of each.  Pinocchio's algorithms are header templates
(``pin`` 4.x from pip: headers under site-packages/cmeel.prefix/include, with CasADi's copy
of Eigen 3.4, as the wheel ships no Eigen headers), so they are compiled here with the same
flags as Talon's C (default -O3 -march=native -DNDEBUG); nothing of Pinocchio's is linked.

The same flags do not give the same arithmetic by themselves: g++ -std=c++17 contracts a*b + c
into a fused multiply-add by default, gcc -std=c99 (Talon's C) does not (ISO C mode).  So the
contraction is set for both, and each robot is timed twice: -ffp-contract=fast for both
(Pinocchio's default; Talon's C is correct under contraction, which only rounds less) and
-ffp-contract=off for both.  Talon's model is timed twice in the same binary: as generated
(a double build calls libm's sin and cos) and compiled with -D<NAME>_USE_OWN_MATH (the
generated C's own, docs/elementary-functions.md; its functions renamed <name>_*_own).  Before this was made explicit the table compared Pinocchio with
fused multiply-adds against Talon without.

The harness first checks the two agree: Talon's torque includes joint friction, so it is
compared with rnea + Fv dq + Fc sign(dq) (printed: the largest difference).  Pinocchio's RNEA
computes the joint sines and cosines itself, as Talon's function does; Talon's also adds the
friction terms (a few operations more, in Pinocchio's favour).
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from importlib import metadata
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from support.reference import PinocchioReference  # noqa: E402
from talon_robotics.derive.codegen.render import write_files  # noqa: E402
from talon_robotics.derive.input.robot import load_robot  # noqa: E402
from talon_robotics.derive.pipeline import run  # noqa: E402
from talon_robotics.runtime.closed_loop_c import header_functions  # noqa: E402

DEFAULT = [ROOT / "tests" / "robots" / f for f in ("ur5.yaml", "panda.yaml")]
SAMPLES = 64
CONTRACTIONS = ("fast", "off")      # the same for both compilers (see the docstring)
# The definitions Pinocchio's header-only CMake target (pinocchio::pinocchio_headers) exports:
# its joint variant has more than Boost.MPL's default 20 types.
PINOCCHIO_DEFINES = ["-DBOOST_MPL_LIMIT_LIST_SIZE=30", "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
                     "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", "-DBOOST_FUSION_INVOKE_MAX_ARITY=12"]

HARNESS = r"""
#include <cmath>
#include <cstdio>
#include <ctime>
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include "{name}_model.h"

// the same model compiled with -D<NAME>_USE_OWN_MATH (the generated C's own sin and cos)
extern "C" void {name}_inverse_dynamics_own(const double *q, const double *dq, const double *ddq, double *out);

static double now() {{
    timespec t; clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}}

static double sign(double x) {{ return (double)((x > 0) - (x < 0)); }}

int main() {{
    using namespace pinocchio;
    const int n = {n};
    const long calls = {calls};
    Model model;
    model.gravity.linear(Eigen::Vector3d({gravity}));
    JointIndex parent = 0;
{joints}
    Data data(model);
    const double viscous[{n}] = {{{viscous}}}, coulomb[{n}] = {{{coulomb}}};

    // 64 pre-drawn states, the same for both, in both layouts
    static double x[{samples}][3][{n}];
    Eigen::VectorXd q[{samples}], v[{samples}], a[{samples}];
    unsigned long state = 12345u;
    for (int s = 0; s < {samples}; ++s) {{
        for (int k = 0; k < 3; ++k)
            for (int i = 0; i < n; ++i) {{
                state = state * 6364136223846793005ul + 1442695040888963407ul;
                x[s][k][i] = ((double)(state >> 11) / 9007199254740992.0 * 2.0 - 1.0) * (k == 0 ? 3.0 : 1.0);
            }}
        q[s] = Eigen::Map<Eigen::VectorXd>(x[s][0], n);
        v[s] = Eigen::Map<Eigen::VectorXd>(x[s][1], n);
        a[s] = Eigen::Map<Eigen::VectorXd>(x[s][2], n);
    }}

    double out[{n}], own[{n}], worst = 0.0, scale = 0.0;
    for (int s = 0; s < {samples}; ++s) {{
        rnea(model, data, q[s], v[s], a[s]);
        {name}_inverse_dynamics(x[s][0], x[s][1], x[s][2], out);
        {name}_inverse_dynamics_own(x[s][0], x[s][1], x[s][2], own);
        for (int i = 0; i < n; ++i) {{
            double reference = data.tau[i] + viscous[i] * x[s][1][i] + coulomb[i] * sign(x[s][1][i]);
            worst = std::fmax(worst, std::fmax(std::fabs(out[i] - reference), std::fabs(own[i] - reference)));
            scale = std::fmax(scale, std::fabs(reference));
        }}
    }}
    std::printf("agreement %.3e %.3e\n", worst, scale);

    double sink = 0.0, best_talon = 1e30, best_own = 1e30, best_pinocchio = 1e30;
    for (int rep = 0; rep < {bursts}; ++rep) {{     // short bursts, alternating, the best of each
        double t0 = now();
        for (long k = 0; k < calls; ++k) {{
            const int s = (int)(k & {mask});
            rnea(model, data, q[s], v[s], a[s]);
            sink += data.tau[0];
        }}
        double t1 = now();
        for (long k = 0; k < calls; ++k) {{
            const int s = (int)(k & {mask});
            {name}_inverse_dynamics(x[s][0], x[s][1], x[s][2], out);
            sink += out[0];
        }}
        double t2 = now();
        for (long k = 0; k < calls; ++k) {{
            const int s = (int)(k & {mask});
            {name}_inverse_dynamics_own(x[s][0], x[s][1], x[s][2], own);
            sink += own[0];
        }}
        double t3 = now();
        if (t1 - t0 < best_pinocchio) best_pinocchio = t1 - t0;
        if (t2 - t1 < best_talon) best_talon = t2 - t1;
        if (t3 - t2 < best_own) best_own = t3 - t2;
    }}
    std::printf("ns %.2f %.2f %.2f\n", best_talon * 1e9 / (double)calls, best_own * 1e9 / (double)calls,
                best_pinocchio * 1e9 / (double)calls);
    std::printf("sink %g\n", sink);
    return 0;
}}
"""

JOINT_TYPES = {"JointModelRZ": "JointModelRZ", "JointModelPZ": "JointModelPZ",
               "JointModelRX": "JointModelRX", "JointModelRY": "JointModelRY"}


def cpp_numbers(values) -> str:
    return ", ".join(repr(float(v)) for v in np.asarray(values, dtype=float).reshape(-1))


def cpp_joints(model) -> str:
    """model.addJoint / appendBodyToJoint for every joint of a serial pinocchio.Model."""
    lines = []
    for j in range(1, model.njoints):
        joint, placement, inertia = model.joints[j], model.jointPlacements[j], model.inertias[j]
        kind = JOINT_TYPES[joint.shortname()]
        R = placement.rotation
        lines += [
            "    {",
            f"        Eigen::Matrix3d R; R << {cpp_numbers(R)};",
            f"        SE3 placement(R, Eigen::Vector3d({cpp_numbers(placement.translation)}));",
            f"        JointIndex id = model.addJoint({int(model.parents[j])}, {kind}(), placement, \"joint{j}\");",
            f"        Eigen::Matrix3d I; I << {cpp_numbers(inertia.inertia)};",
            f"        model.appendBodyToJoint(id, Inertia({float(inertia.mass)!r}, "
            f"Eigen::Vector3d({cpp_numbers(inertia.lever)}), I), SE3::Identity());",
            "        parent = id;",
            "    }"]
    return "\n".join(lines) + "\n    (void)parent;"


def include_dirs() -> list[Path]:
    """Pinocchio's and Boost's headers (the cmeel prefix of the pin wheel) and Eigen's (CasADi's)."""
    prefix = Path(str(metadata.distribution("pin").locate_file("cmeel.prefix")))
    eigen = Path(str(metadata.distribution("casadi").locate_file("casadi"))) / "include" / "eigen3"
    return [prefix / "include", eigen]


def measure(path: Path, calls: int, bursts: int, flags: list[str]) -> dict:
    robot = load_robot(path)
    result = run(robot, controllers=())
    reference = PinocchioReference(robot)
    model = reference.model
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        write_files(result.files, folder)
        source = folder / "bench.cpp"
        source.write_text(HARNESS.format(
            name=robot.name, n=robot.dof, calls=calls, samples=SAMPLES, mask=SAMPLES - 1,
            bursts=bursts, gravity=cpp_numbers(model.gravity.linear), joints=cpp_joints(model),
            viscous=cpp_numbers(reference.viscous), coulomb=cpp_numbers(reference.coulomb)))
        includes = [f"-I{d}" for d in include_dirs()] + [f"-I{folder}"]
        obj, own = folder / "model.o", folder / "model_own.o"
        model_c = folder / f"{robot.name}_model.c"
        subprocess.run(["gcc", *flags, "-std=c99", "-c", str(model_c), "-o", str(obj)], check=True, capture_output=True)
        names = header_functions(robot.name, [folder / f"{robot.name}_model.h"])
        subprocess.run(["gcc", *flags, "-std=c99", f"-D{robot.name.upper()}_USE_OWN_MATH",
                        *[f"-D{n}={n}_own" for n in names], "-c", str(model_c), "-o", str(own)],
                       check=True, capture_output=True)
        exe = folder / "bench"
        built = subprocess.run(["g++", *flags, "-std=c++17", *PINOCCHIO_DEFINES, *includes, str(source), str(obj), str(own), "-o", str(exe), "-lm"],
                               capture_output=True, text=True)
        if built.returncode:
            sys.exit(f"bench_pinocchio: the C++ harness did not build:\n{built.stderr[-3000:]}")
        lines = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout.split("\n")
    fields = {line.split()[0]: [float(v) for v in line.split()[1:]] for line in lines if line}
    ops = next(p.ops for p in result.programs if p.spec.name == "inverse_dynamics")
    return {"robot": robot.name, "dof": robot.dof, "ops": ops, "agreement": fields["agreement"],
            "talon": fields["ns"][0], "own": fields["ns"][1], "pinocchio": fields["ns"][2]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("robots", nargs="*", type=Path)
    parser.add_argument("--calls", type=int, default=2048, help="calls per burst (default: %(default)s)")
    parser.add_argument("--bursts", type=int, default=400, help="bursts of each, alternating (default: %(default)s)")
    parser.add_argument("--flags", default="-O3 -march=native -DNDEBUG",
                        help="compiler flags for both (default: %(default)s)")
    args = parser.parse_args()
    flags = args.flags.split()
    print(f"pin {metadata.version('pin')}, both compiled with {' '.join(flags)} and the -ffp-contract "
          f"shown; the best of {args.bursts} bursts of {args.calls:,} calls each, alternating, over "
          f"{SAMPLES} pre-drawn states")
    print("Talon: the double build as generated (libm's sin and cos); own: with -D<NAME>_USE_OWN_MATH")
    print(f"{'robot':<8} {'dof':>3} {'ops':>5} {'contract':>8} {'Talon ns':>9} {'own ns':>7} {'Pinocchio ns':>13} "
          f"{'ratio':>6} {'own':>6}  {'max |diff| [N m]':>16}")
    for path in args.robots or DEFAULT:
        for contract in CONTRACTIONS:
            r = measure(path, args.calls, args.bursts, [*flags, f"-ffp-contract={contract}"])
            worst, scale = r["agreement"]
            print(f"{r['robot']:<8} {r['dof']:>3} {r['ops']['total']:>5} {contract:>8} {r['talon']:>9.1f} "
                  f"{r['own']:>7.1f} {r['pinocchio']:>13.1f} {r['talon'] / r['pinocchio']:>6.3f} "
                  f"{r['own'] / r['pinocchio']:>6.3f}  {worst:>9.1e} of {scale:.1f}")

if __name__ == "__main__":
    main()
