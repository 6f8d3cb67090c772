"""The generated C's own sin, cos, exp and tanh (derive/codegen/c/elementary.py) against long
double libm on the host, in float and in double: the largest error in ulp of the type over
random arguments, the arguments nearest multiples of pi/2 (where the reduction cancels), the
edges of the fast path, and the values the fast path hands to libm (NaN, infinities, large
arguments), which must come back bit for bit as libm's.

The bounds: each function ends in a few additions and multiplications in the working
precision without fused multiply-add, and each rounds by half an ulp, so sin and cos (a
select of two kernels) stay below 2 ulp, exp below 1.5 and tanh (a quotient of two rounded
values) below 3; measured: 1.55, 1.01 and 2.52."""
from __future__ import annotations

import subprocess

import pytest
from support.harness import STRICT_FLAGS
from talon_robotics.derive.codegen.c import elementary

BOUND = {"sin": 2.0, "cos": 2.0, "exp": 1.5, "tanh": 3.0}
RANGES = {"sin": [(-7, 7), (-150, 150), (-1e-3, 1e-3)],
          "cos": [(-7, 7), (-150, 150), (1.5, 1.65)],
          "exp": [(-80, 80), (-1, 1), (-1e-6, 1e-6)],
          "tanh": [(-10, 10), (-0.5, 0.5), (-1e-4, 1e-4)]}
SAMPLES = 400_000

HARNESS = r"""
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
typedef REAL t_real;
BLOCK
typedef long double L;
static unsigned long long seed = 88172645463325252ULL;
static double uniform(void)
{
    seed ^= seed << 13; seed ^= seed >> 7; seed ^= seed << 17;
    return (double)(seed >> 11) / 9007199254740992.0;
}
/* |got - ref| in ulp of ref in t_real */
static double ulps(t_real got, L ref)
{
    int e;
    if (ref == 0.0L) return got == 0 ? 0.0 : 1e30;
    (void)frexpl(fabsl(ref), &e);
    return (double)(fabsl((L)got - ref) / ldexpl(1.0L, e - BITS));
}
static int same(t_real a, t_real b) { return (a != a && b != b) || memcmp(&a, &b, sizeof a) == 0; }
#define RANGE(fn, lfn, lo, hi) do { double worst = 0; long i; \
    for (i = 0; i < SAMPLES; ++i) { \
        t_real x = (t_real)((lo) + ((hi) - (lo)) * uniform()); \
        double u = ulps(t_##fn(x), lfn((L)x)); if (u > worst) worst = u; } \
    printf("%s %.6f\n", #fn, worst); } while (0)
#define LIBM_SAME(fn, x) printf("libm %s %g %d\n", #fn, (double)(x), same(t_##fn(x), T_##fn##_LIBM(x)))
#define T_sin_LIBM LIBM(sin)
#define T_cos_LIBM LIBM(cos)
#define T_exp_LIBM LIBM(exp)
#define T_tanh_LIBM LIBM(tanh)
int main(void)
{
    static const t_real special[] = {0.0, -0.0, INFINITY, -INFINITY, NAN, 1e30, -1e30, 250.0, -3e5,
                                     800.0, -800.0, 100.0, -100.0, 30.0, -30.0, 710.0, -710.0};
    double worst = 0;
    long k;
    int i, d;
RANGES
    for (k = 1; k <= 127; ++k) {            /* the nearest values to k pi/2 and their neighbours */
        t_real x0 = (t_real)((L)k * 1.5707963267948966192313216916397514L);
        for (d = -2; d <= 2; ++d) {
            t_real x = d == 0 ? x0 : (t_real)nextafterl((L)x0, d < 0 ? -1e30L : 1e30L);
            double u = ulps(t_sin(x), sinl((L)x)), v = ulps(t_cos(x), cosl((L)x));
            if (u > worst) worst = u;
            if (v > worst) worst = v;
        }
    }
    printf("near %.6f\n", worst);
    for (i = 0; i < (int)(sizeof special / sizeof special[0]); ++i) {
        const t_real x = special[i];
        if (!(fabs((double)x) < (double)TRIG_LIMIT)) { LIBM_SAME(sin, x); LIBM_SAME(cos, x); }
        if (!(fabs((double)x) < (double)EXP_LIMIT)) { LIBM_SAME(exp, x); }
        if (!(fabs((double)x) < (double)TANH_ONE) || x == 0) { LIBM_SAME(tanh, x); }
    }
    LIBM_SAME(sin, (t_real)0.0); LIBM_SAME(cos, (t_real)0.0); LIBM_SAME(cos, (t_real)-0.0);
    LIBM_SAME(exp, (t_real)0.0); LIBM_SAME(exp, (t_real)-0.0);
    return 0;
}
"""


def harness(tmp_path, precision: str) -> list[str]:
    single = precision == "float"
    p = elementary.FLOAT if single else elementary.DOUBLE
    ranges = "\n".join(f"    RANGE({fn}, {fn}l, {lo!r}, {hi!r});" for fn, spans in RANGES.items()
                       for lo, hi in spans)
    source = (HARNESS.replace("REAL", precision)
              .replace("BLOCK", ("#define T_USE_FLOAT\n" if single else "#define T_USE_OWN_MATH\n")
                       + "\n".join(elementary.block("t", set(elementary.OWN))))
              .replace("RANGES", ranges)
              .replace("BITS", "24" if single else "53").replace("SAMPLES", str(SAMPLES))
              .replace("TRIG_LIMIT", p.trig_limit).replace("EXP_LIMIT", p.exp_limit).replace("TANH_ONE", p.tanh_one))
    source = source.replace("#include <math.h>", "#include <math.h>\n#define LIBM(fn) " + ("fn##f" if single else "fn"))
    path = tmp_path / f"elementary_{precision}.c"
    path.write_text(source)
    binary = tmp_path / f"elementary_{precision}"
    flags = [f for f in STRICT_FLAGS if f not in ("-Wconversion", "-Wdouble-promotion", "-pedantic")]
    subprocess.run(["gcc", *flags, "-O2", "-ffp-contract=off", str(path),
                    "-o", str(binary), "-lm"], check=True, capture_output=True, text=True)
    return subprocess.run([str(binary)], check=True, capture_output=True, text=True).stdout.splitlines()


@pytest.fixture(scope="module")
def printed(tmp_path_factory) -> dict:
    """The harness's output for each precision, built and run once for the module's tests."""
    folder = tmp_path_factory.mktemp("elementary")
    return {precision: harness(folder, precision) for precision in ("float", "double")}


def long_double_is_wider() -> bool:
    import numpy as np
    return np.finfo(np.longdouble).nmant >= 63


pytestmark = pytest.mark.skipif(not long_double_is_wider(), reason="long double is no wider than double here")


@pytest.mark.parametrize("precision", ["float", "double"])
def test_error_within_bounds(printed, precision):
    lines = printed[precision]
    errors = [(fn, float(value)) for fn, value in (line.split() for line in lines if len(line.split()) == 2)
              if fn in BOUND]
    assert len(errors) == sum(len(v) for v in RANGES.values())
    for fn, value in errors:
        assert value < BOUND[fn], (precision, fn, value)
    near = [float(line.split()[1]) for line in lines if line.startswith("near ")]
    assert near and near[0] < BOUND["sin"], (precision, near)


@pytest.mark.parametrize("precision", ["float", "double"])
def test_outside_the_fast_path_is_libm(printed, precision):
    """NaN, infinities and arguments beyond the fast path's range give libm's value bit for
    bit (tanh's saturation: +-1 exactly, as libm's), and so do the zeros, but for sin(-0):
    the fast path returns +0 there (libm -0), a sign no joint angle carries."""
    lines = printed[precision]
    checks = [line for line in lines if line.startswith("libm ")]
    assert len(checks) > 40
    assert all(line.endswith(" 1") for line in checks), [line for line in checks if not line.endswith(" 1")]


def test_block_only_for_used_functions():
    assert elementary.block("robot", {"sqrt", "fabs"}) == []
    only_exp = "\n".join(elementary.block("robot", {"exp"}))
    assert "robot_exp(" in only_exp and "robot_sin" not in only_exp and "robot_tanh" not in only_exp
    trig = "\n".join(elementary.block("robot", {"cos"}))
    assert "robot_cos(" in trig and "robot_sin(" not in trig and "robot_exp" not in trig


def test_which_builds_use_them(tmp_path):
    """Float builds use them, double builds libm's unless -D<NAME>_USE_OWN_MATH;
    -D<NAME>_USE_LIBM and -ffast-math keep libm's in both."""
    source = "\n".join(["#include <math.h>", "#ifdef ROBOT_USE_FLOAT", "typedef float robot_real;", "#else",
                        "typedef double robot_real;", "#endif", *elementary.block("robot", {"sin"}),
                        "robot_real call(robot_real x) { return ROBOT_SIN(x); }"])
    path = tmp_path / "which.c"
    path.write_text(source)
    cases = [([], False), (["-DROBOT_USE_OWN_MATH"], True), (["-DROBOT_USE_FLOAT"], True),
             (["-DROBOT_USE_FLOAT", "-DROBOT_USE_LIBM"], False), (["-DROBOT_USE_OWN_MATH", "-DROBOT_USE_LIBM"], False),
             (["-DROBOT_USE_FLOAT", "-ffast-math"], False)]
    for flags, own in cases:
        out = subprocess.run(["gcc", "-std=c99", "-O2", *flags, "-E", str(path)], check=True,
                             capture_output=True, text=True).stdout
        body = out[out.index("robot_real call"):]
        assert ("robot_sin(x)" in body) == own, (flags, body)
        assert own or ("sinf(x)" if "-DROBOT_USE_FLOAT" in flags else "sin(x)") in body, (flags, body)
