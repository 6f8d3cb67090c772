"""The generated C as a firmware project will build it: warning-free under strict flags in
double and float, cross-compiled for a Cortex-M4 without any silent promotion to double, free
of dynamic memory and mutable globals, clean under AddressSanitizer and UBSan, and usable as
docs/using-generated-c.md shows."""
from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from derive.robot import DEFAULT_ROBOT
from harness import ALL_ROBOT_FILES, ROOT, STRICT_FLAGS, relative_error

# Beyond harness.STRICT_FLAGS, all of these pass today.  Known to fail, and left out:
# -Wunused-macros (the source defines every <NAME>_SIN-style macro, used or not) and, in
# double, -Wunsuffixed-float-constants (unsuffixed literals are the double build's design).
EXTRA_FLAGS = ["-Wshadow", "-Wstrict-prototypes", "-Wmissing-prototypes", "-Wcast-qual",
               "-Wfloat-equal", "-Wvla", "-Wundef", "-Wredundant-decls", "-Wcast-align"]
FLAGS = [*STRICT_FLAGS, *EXTRA_FLAGS, "-O2"]   # -O2: some warnings need the optimiser's analysis
CORTEX_M4 = ["-mcpu=cortex-m4", "-mthumb", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard"]
PANDA = ROOT / "tests" / "robots" / "panda.yaml"
UR5 = ROOT / "tests" / "robots" / "ur5.yaml"
EXAMPLE = ROOT / "docs" / "examples" / "main.c"
MAKE_FRAGMENT = ROOT / "docs" / "examples" / "talon_model.mk"

# Double-precision <math.h> functions; a float build must call only their f-suffixed forms.
DOUBLE_LIBM = {"sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh",
               "exp", "log", "log10", "pow", "sqrt", "fabs", "floor", "ceil", "fmod", "hypot",
               "sincos", "cbrt", "expm1", "log1p", "round", "trunc", "copysign", "fmin", "fmax"}
# ARM EABI soft-double helpers (__aeabi_dmul, __aeabi_f2d, __aeabi_d2f ...) and libgcc's
# generic names (__muldf3, __extendsfdf2 ...): any of them means double arithmetic.
SOFT_DOUBLE = re.compile(r"^__aeabi_(d|\w*2d$)|^__\w*df\w*$")


def robot_ids(paths):
    return [p.stem for p in paths]


def define_float(name: str) -> str:
    return f"-D{name.upper()}_USE_FLOAT"


def run_checked(command, **kwargs) -> subprocess.CompletedProcess:
    completed = subprocess.run(command, capture_output=True, text=True, **kwargs)
    assert completed.returncode == 0, f"{' '.join(map(str, command))}\n{completed.stderr}"
    return completed


def compile_concurrently(jobs: dict) -> dict:
    """{key: command} -> {key: CompletedProcess}, all compilers running at once (2 cores)."""
    running = {k: subprocess.Popen(c, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
               for k, c in jobs.items()}
    results = {}
    for key, process in running.items():
        stdout, stderr = process.communicate()
        results[key] = subprocess.CompletedProcess(jobs[key], process.returncode, stdout, stderr)
    return results


def symbols(nm: str, obj: Path) -> list[tuple[str, str]]:
    """(type letter, name) of every symbol nm lists, undefined ones included."""
    lines = run_checked([nm, str(obj)]).stdout.splitlines()
    return [(parts[-2], parts[-1]) for parts in (line.split() for line in lines) if len(parts) >= 2]


# ---- host builds: strict warnings, no dynamic memory, no globals ----------------------------

@pytest.fixture(scope="module")
def host_objects(generated_robots, tmp_path_factory):
    """Robot file -> {"double": result, "float": result}, each with .object; compiled once."""
    cache = {}

    def get(path):
        if path not in cache:
            generated = generated_robots(path)
            folder = tmp_path_factory.mktemp(f"{path.stem}_objects")
            objects = {p: folder / f"{generated.name}_{p}.o" for p in ("double", "float")}
            defines = {"double": [], "float": [define_float(generated.name)]}
            jobs = {p: ["gcc", *FLAGS, *defines[p], "-c", str(generated.path(".c")), "-o", str(o)]
                    for p, o in objects.items()}
            results = compile_concurrently(jobs)
            for p, result in results.items():
                result.object = objects[p]
            cache[path] = results
        return cache[path]
    return get


@pytest.mark.parametrize("path", ALL_ROBOT_FILES, ids=robot_ids(ALL_ROBOT_FILES))
def test_compiles_without_any_warning(path, host_objects):
    for precision, result in host_objects(path).items():
        assert result.returncode == 0 and not result.stderr, \
            f"{precision}: {' '.join(result.args)}\n{result.stderr}"


@pytest.mark.parametrize("path", ALL_ROBOT_FILES, ids=robot_ids(ALL_ROBOT_FILES))
def test_no_dynamic_memory_and_no_mutable_globals(path, generated_robots, host_objects):
    """Firmware needs a fixed memory footprint and re-entrant functions.  VLAs are rejected
    by -Wvla in the strict build; here: no allocator call in the source, and an object with
    nothing but code, its constant pool (local 'r' symbols) and libm references."""
    generated = generated_robots(path)
    source = generated.path(".c").read_text()
    allocations = re.findall(r"\b(malloc|calloc|realloc|free|alloca|__builtin_alloca)\s*\(", source)
    assert not allocations, f"dynamic memory: {allocations}"
    for precision, result in host_objects(path).items():
        assert result.returncode == 0, result.stderr
        table = symbols("nm", result.object)
        data = [(t, s) for t, s in table if t not in "TtrU"]
        assert not data, f"{precision}: data or bss symbols {data}"
        exported = [s for t, s in table if t == "T" and not s.startswith(f"{generated.name}_")]
        assert not exported, f"{precision}: exported symbols outside the {generated.name}_ prefix"
        sections = run_checked(["size", "-A", str(result.object)]).stdout
        sizes = dict(re.findall(r"^(\.(?:data|bss)\S*)\s+(\d+)", sections, re.M))
        assert all(int(v) == 0 for v in sizes.values()), f"{precision}: {sizes}"


def test_header_is_valid_cpp(generated_robots, tmp_path):
    """The header's extern "C" block lets C++ firmware include it; check it compiles so."""
    if shutil.which("g++") is None:
        pytest.skip("g++ is not installed")
    generated = generated_robots(DEFAULT_ROBOT)
    source = tmp_path / "include.cpp"
    source.write_text(f'#include "{generated.name}_model.h"\n'
                      f"void (*keep)(const {generated.name}_real *, {generated.name}_real *) = "
                      f"{generated.name}_gravity_torque;\n")
    run_checked(["g++", "-std=c++11", "-pedantic", "-Wall", "-Wextra", "-Werror", "-c",
                 f"-I{generated.folder}", str(source), "-o", str(tmp_path / "include.o")])


# ---- Cortex-M4 cross build --------------------------------------------------------------

@pytest.mark.skipif(shutil.which("arm-none-eabi-gcc") is None, reason="arm-none-eabi-gcc is not installed")
@pytest.mark.parametrize("path", [DEFAULT_ROBOT, PANDA], ids=robot_ids([DEFAULT_ROBOT, PANDA]))
def test_cortex_m4_float_build_never_uses_double(path, generated_robots, tmp_path):
    """The FPv4-SP unit does single precision only: one double operation anywhere becomes a
    call into the soft-double library.  The double build of the same source is the control
    that shows the check can see such calls."""
    generated = generated_robots(path)
    objects = {p: tmp_path / f"{p}.o" for p in ("float", "double")}
    defines = {"float": [define_float(generated.name)], "double": []}
    jobs = {p: ["arm-none-eabi-gcc", *CORTEX_M4, *FLAGS, *defines[p], "-c",
                str(generated.path(".c")), "-o", str(o)] for p, o in objects.items()}
    for precision, result in compile_concurrently(jobs).items():
        assert result.returncode == 0 and not result.stderr, f"{precision}:\n{result.stderr}"

    def double_references(obj):
        undefined = {s for t, s in symbols("arm-none-eabi-nm", obj) if t == "U"}
        return sorted(s for s in undefined if s in DOUBLE_LIBM or SOFT_DOUBLE.match(s))

    assert double_references(objects["float"]) == [], "the float build promotes to double"
    assert double_references(objects["double"]), "control: the double build must be detected"


# ---- AddressSanitizer and UBSan over every function --------------------------------------

SANITIZE = ["-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-g", "-O1"]

DRIVER = """\
/* Calls every generated function on random inputs; exact-size stack buffers let ASan see any
   out-of-bounds access, and a sentinel shows any output entry left unwritten. */
#include <stdio.h>
{includes}

#define CALLS {calls}
#define SENTINEL 1.0e300

static unsigned long long lcg = 0x2545F4914F6CDD1DULL;

/* Uniform in [-4, 4), with exact zeros one time in 16 (sign(0), atan2(0, 0) paths). */
static double random_value(void)
{{
    lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
    if ((lcg >> 60) == 0) {{
        return 0.0;
    }}
    return (double)(lcg >> 11) * (8.0 / 9007199254740992.0) - 4.0;
}}

static int unwritten(const double *out, int size, const char *function)
{{
    int i;
    for (i = 0; i < size; ++i) {{
        if (out[i] >= SENTINEL) {{
            fprintf(stderr, "%s: out[%d] not written\\n", function, i);
            return 1;
        }}
    }}
    return 0;
}}

int main(void)
{{
    long k;
    int i, failures = 0;
    for (k = 0; k < CALLS && failures == 0; ++k) {{
{body}
    }}
    printf("%ld rounds\\n", k);
    return failures != 0;
}}
"""

CALL = """\
        {{
{declarations}
{fills}
            for (i = 0; i < {out_size}; ++i) {{ {out}[i] = SENTINEL; }}
            {symbol}({arguments});
            failures += unwritten({out}, {out_size}, "{symbol}");
        }}"""


def driver_calls(generated) -> str:
    """One block per generated function, its buffers sized from the spec; double build."""
    blocks = []
    for program in generated.result.programs:
        spec = program.spec
        assert len(spec.outputs) == 1, "the driver checks one output per function"
        (out,) = spec.outputs
        blocks.append(CALL.format(
            declarations="\n".join(f"            double {a.name}[{a.size}];" for a in (*spec.inputs, out)),
            fills="\n".join(f"            for (i = 0; i < {a.size}; ++i) {{ {a.name}[i] = random_value(); }}"
                            for a in spec.inputs),
            out=out.name, out_size=out.size, symbol=f"{generated.name}_{spec.name}",
            arguments=", ".join(a.name for a in (*spec.inputs, out))))
    return "\n".join(blocks)


@pytest.fixture(scope="module")
def sanitizers_work(tmp_path_factory):
    """Skip when the sanitizer runtimes are missing or cannot run here (some sandboxes forbid
    what ASan and LeakSanitizer need)."""
    folder = tmp_path_factory.mktemp("sanitizer_probe")
    (folder / "probe.c").write_text("int main(void) { return 0; }\n")
    built = subprocess.run(["gcc", *SANITIZE, str(folder / "probe.c"), "-o", str(folder / "probe")],
                           capture_output=True, text=True)
    if built.returncode != 0:
        pytest.skip(f"no ASan/UBSan runtime: {built.stderr.strip()[:200]}")
    ran = subprocess.run([str(folder / "probe")], capture_output=True, text=True)
    if ran.returncode != 0 or ran.stderr:
        pytest.skip(f"sanitized programs cannot run here: {ran.stderr.strip()[:200]}")


def test_sanitizers_find_nothing(sanitizers_work, generated_robots, tmp_path):
    models = [generated_robots(p) for p in (DEFAULT_ROBOT, UR5)]
    driver = tmp_path / "driver.c"
    driver.write_text(DRIVER.format(
        includes="\n".join(f'#include "{g.name}_model.h"' for g in models), calls=10000,
        body="\n".join(driver_calls(g) for g in models)))
    executable = tmp_path / "driver"
    run_checked(["gcc", *STRICT_FLAGS, *SANITIZE, *(f"-I{g.folder}" for g in models), str(driver),
                 *(str(g.path(".c")) for g in models), "-o", str(executable), "-lm"])
    ran = subprocess.run([str(executable)], capture_output=True, text=True, timeout=120,
                         env={"ASAN_OPTIONS": "detect_leaks=1:abort_on_error=0",
                              "UBSAN_OPTIONS": "print_stacktrace=1"})
    assert ran.returncode == 0 and ran.stderr == "", ran.stderr[-4000:]
    assert ran.stdout.strip() == "10000 rounds"


# ---- the documented example -------------------------------------------------------------

def printed_vectors(stdout: str) -> dict[str, np.ndarray]:
    """Lines "name: v0 v1 ..." of the example's output."""
    vectors = {}
    for line in stdout.splitlines():
        name, _, values = line.partition(":")
        vectors[name.strip()] = np.array([float(v) for v in values.split()])
    return vectors


def check_example_output(stdout: str, python, tolerance: float):
    printed = printed_vectors(stdout)
    q, dq, ddq = printed["q"], printed["dq"], printed["ddq"]
    assert relative_error(printed["tau"], python.inverse_dynamics(q, dq, ddq)) <= tolerance
    assert relative_error(printed["gravity"], python.gravity_torque(q)) <= tolerance


def test_documented_example_runs(generated_robots, tmp_path):
    """docs/examples/main.c builds with the strict flags and prints the generated Python's
    inverse dynamics and gravity torque (at the state it prints)."""
    generated = generated_robots(DEFAULT_ROBOT)
    executable = tmp_path / "example"
    run_checked(["gcc", *FLAGS, f"-I{generated.folder}", str(EXAMPLE), str(generated.path(".c")),
                 "-o", str(executable), "-lm"])
    check_example_output(run_checked([str(executable)]).stdout, generated.python(), 1e-12)


@pytest.mark.skipif(shutil.which("make") is None, reason="make is not installed")
@pytest.mark.parametrize("use_float", [0, 1], ids=["double", "float"])
def test_makefile_fragment_builds_the_example(use_float, generated_robots, tmp_path):
    """A project Makefile that includes docs/examples/talon_model.mk and uses only its
    variables; the float build must agree to float accuracy."""
    generated = generated_robots(DEFAULT_ROBOT)
    (tmp_path / "Makefile").write_text(
        f"TALON_ROBOT := {generated.name}\n"
        f"TALON_MODEL_DIR := {generated.folder}\n"
        f"TALON_MODEL_USE_FLOAT := {use_float}\n"
        f"include {MAKE_FRAGMENT}\n"
        f"CFLAGS := {' '.join(FLAGS)}\n"
        f"example: {EXAMPLE} $(TALON_MODEL_SRC)\n"
        f"\t$(CC) $(CFLAGS) $(TALON_MODEL_CFLAGS) $^ -o $@ $(TALON_MODEL_LDLIBS)\n")
    run_checked(["make", "-s", "CC=gcc", "example"], cwd=tmp_path)
    stdout = run_checked([str(tmp_path / "example")]).stdout
    check_example_output(stdout, generated.python(), 1e-5 if use_float else 1e-12)
