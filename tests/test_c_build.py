"""The generated C as a firmware project will build it: warning-free under strict flags in
double and float, cross-compiled for a Cortex-M4 without any silent promotion to double, free
of dynamic memory and mutable globals, clean under AddressSanitizer and UBSan, and usable as
docs/using-generated-c.md shows."""
from __future__ import annotations

import os
import re
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from support.harness import ALL_ROBOT_FILES, ROOT, STRICT_FLAGS, relative_error
from talon_robotics.derive.input.robot import DEFAULT_ROBOT

# The contract (harness.STRICT_FLAGS), plus -Wvla: C99 allows VLAs, firmware must not have them.
FLAGS = [*STRICT_FLAGS, "-Wvla", "-O2"]      # -O2: some warnings need the optimiser's analysis
# More warnings, front-end only (checked with -fsyntax-only, so a failure here stays apart from
# the contract).  Known to fail, and left out: in double, -Wunsuffixed-float-constants
# (unsuffixed literals are the double build's design).
EXTRA_FLAGS = ["-Wshadow", "-Wstrict-prototypes", "-Wmissing-prototypes", "-Wcast-qual",
               "-Wfloat-equal", "-Wundef", "-Wredundant-decls", "-Wcast-align", "-Wunused-macros"]
CORTEX_M4 = ["-mcpu=cortex-m4", "-mthumb", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard"]
PANDA = ROOT / "tests" / "robots" / "panda.yaml"
UR5 = ROOT / "tests" / "robots" / "ur5.yaml"
EXAMPLE = ROOT / "docs" / "examples" / "main.c"
MAKE_FRAGMENT = ROOT / "docs" / "examples" / "talon_model.mk"
DOC_PAGE = ROOT / "docs" / "using-generated-c.md"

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


@dataclass
class Build:
    command: list
    output: Path | None = None       # the object, if the command writes one
    returncode: int = 0
    stderr: str = ""

    def describe(self) -> str:
        return f"{' '.join(map(str, self.command))}\n{self.stderr}"


def compile_concurrently(builds: dict) -> dict:
    """Run every Build's compiler at once (the tests get 2 cores); fills in the results."""
    running = {k: subprocess.Popen(b.command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
               for k, b in builds.items()}
    for key, process in running.items():
        _, builds[key].stderr = process.communicate()
        builds[key].returncode = process.returncode
    return builds


def object_builds(compiler: str, flags: list, generated, folder: Path,
                  precisions=("double", "float"), pattern="*.c") -> dict:
    """(source name, precision) -> Build of an object, for every generated .c (the model and
    any other module derive writes), by default in double and in float."""
    defines = {"double": [], "float": [define_float(generated.name)]}
    builds = {}
    for source in sorted(generated.folder.glob(pattern)):
        for precision in precisions:
            output = folder / f"{source.stem}_{precision}.o"
            builds[(source.name, precision)] = Build(
                [compiler, *flags, *defines[precision], "-c", str(source), "-o", str(output)], output)
    return compile_concurrently(builds)


def symbols(nm: str, obj: Path) -> list[tuple[str, str]]:
    """(type letter, name) of every symbol nm lists, undefined ones included."""
    lines = run_checked([nm, str(obj)]).stdout.splitlines()
    return [(parts[-2], parts[-1]) for parts in (line.split() for line in lines) if len(parts) >= 2]


# ---- host builds: strict warnings, no dynamic memory, no globals ----------------------------

@pytest.fixture(scope="module")
def host_objects(generated_robots, tmp_path_factory):
    """Robot file -> object_builds with gcc, compiled once per module."""
    cache = {}

    def get(path):
        if path not in cache:
            folder = tmp_path_factory.mktemp(f"{path.stem}_objects")
            cache[path] = object_builds("gcc", FLAGS, generated_robots(path), folder)
        return cache[path]
    return get


@pytest.mark.parametrize("path", ALL_ROBOT_FILES, ids=robot_ids(ALL_ROBOT_FILES))
def test_compiles_without_any_warning(path, host_objects):
    builds = host_objects(path)
    assert builds, "derive wrote no C"
    for build in builds.values():
        assert build.returncode == 0 and not build.stderr, build.describe()


def extra_warning_builds(generated, flags_for) -> dict:
    """-fsyntax-only builds of every generated .c with flags_for(source name) extra flags."""
    builds = {}
    for source in sorted(generated.folder.glob("*.c")):
        for precision, defines in (("double", []), ("float", [define_float(generated.name)])):
            builds[(source.name, precision)] = Build(
                ["gcc", *STRICT_FLAGS, *flags_for(source.name), *defines, "-fsyntax-only", str(source)])
    return compile_concurrently(builds)


@pytest.mark.parametrize("path", ALL_ROBOT_FILES, ids=robot_ids(ALL_ROBOT_FILES))
def test_compiles_without_extra_warnings(path, generated_robots):
    builds = extra_warning_builds(generated_robots(path), lambda name: EXTRA_FLAGS)
    failures = [b.describe() for b in builds.values() if b.returncode != 0 or b.stderr]
    assert not failures, "\n".join(failures)[:6000]


@pytest.mark.parametrize("path", ALL_ROBOT_FILES, ids=robot_ids(ALL_ROBOT_FILES))
def test_no_dynamic_memory_and_no_mutable_globals(path, generated_robots, host_objects):
    """Firmware needs a fixed memory footprint and re-entrant functions.  VLAs are rejected
    by -Wvla in the strict build; here: no allocator call in the source, and an object with
    nothing but code, its constant pool (local 'r' symbols) and libm references."""
    generated = generated_robots(path)
    for source in generated.folder.glob("*.c"):
        calls = re.findall(r"\b(malloc|calloc|realloc|free|alloca|__builtin_alloca)\s*\(", source.read_text())
        assert not calls, f"{source.name}: dynamic memory {calls}"
    for key, build in host_objects(path).items():
        assert build.returncode == 0, build.describe()
        table = symbols("nm", build.output)
        data = [(t, s) for t, s in table if t not in "TtrU"]
        assert not data, f"{key}: data or bss symbols {data}"
        exported = [s for t, s in table if t == "T" and not s.startswith(f"{generated.name}_")]
        assert not exported, f"{key}: exported symbols outside the {generated.name}_ prefix"
        sections = run_checked(["size", "-A", str(build.output)]).stdout
        sizes = dict(re.findall(r"^(\.(?:data|bss)\S*)\s+(\d+)", sections, re.M))
        assert all(int(v) == 0 for v in sizes.values()), f"{key}: {sizes}"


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
    call into the soft-double library.  The double build of the model is the control that
    shows the check can see such calls."""
    generated, flags = generated_robots(path), [*CORTEX_M4, *FLAGS]
    floats = object_builds("arm-none-eabi-gcc", flags, generated, tmp_path, ["float"])
    (control,) = object_builds("arm-none-eabi-gcc", flags, generated, tmp_path, ["double"],
                               f"{generated.name}_model.c").values()
    for build in [*floats.values(), control]:
        assert build.returncode == 0 and not build.stderr, build.describe()

    def double_references(build):
        undefined = {s for t, s in symbols("arm-none-eabi-nm", build.output) if t == "U"}
        return sorted(s for s in undefined if s in DOUBLE_LIBM or SOFT_DOUBLE.match(s))

    for (source, _), build in floats.items():
        assert double_references(build) == [], f"{source}: the float build promotes to double"
    assert double_references(control), "control: the double build's calls must be detected"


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
    """One block per generated model function, its buffers sized from the spec; double build.
    A scalar input is a one-element buffer passed by value."""
    blocks = []
    for program in generated.result.programs:
        spec = program.spec
        assert len(spec.outputs) == 1, f"{spec.name}: the driver checks one output per function"
        assert not any(a.fields for a in spec.inputs), f"{spec.name}: the driver has no structs"
        (out,) = spec.outputs
        blocks.append(CALL.format(
            declarations="\n".join(f"            double {a.name}[{a.size}];" for a in (*spec.inputs, out)),
            fills="\n".join(f"            for (i = 0; i < {a.size}; ++i) {{ {a.name}[i] = random_value(); }}"
                            for a in spec.inputs),
            out=out.name, out_size=out.size, symbol=f"{generated.name}_{spec.name}",
            arguments=", ".join(a.name if a.shape else f"{a.name}[0]" for a in (*spec.inputs, out))))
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
                         env={**os.environ, "ASAN_OPTIONS": "detect_leaks=1", "UBSAN_OPTIONS": "print_stacktrace=1"})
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


def check_example_output(stdout: str, python, use_float: bool = False):
    """The printed torques against the generated Python at the printed state: to 1e-12 in
    double; in float to float accuracy but *not* to 1e-12, which would mean that the float
    define never reached the build."""
    printed = printed_vectors(stdout)
    q, dq, ddq = printed["q"], printed["dq"], printed["ddq"]
    error = max(relative_error(printed["tau"], python.inverse_dynamics(q, dq, ddq)),
                relative_error(printed["gravity"], python.gravity_torque(q)))
    if use_float:
        assert 1e-12 < error <= 1e-5, f"float build: relative error {error:.3g}"
    else:
        assert error <= 1e-12, f"double build: relative error {error:.3g}"


def test_documented_example_runs(generated_robots, tmp_path):
    """docs/examples/main.c builds with the strict flags and prints the generated Python's
    inverse dynamics and gravity torque (at the state it prints)."""
    generated = generated_robots(DEFAULT_ROBOT)
    executable = tmp_path / "example"
    run_checked(["gcc", *FLAGS, f"-I{generated.folder}", str(EXAMPLE), str(generated.path(".c")),
                 "-o", str(executable), "-lm"])
    check_example_output(run_checked([str(executable)]).stdout, generated.python())


@pytest.mark.parametrize("use_float", [False, True], ids=["double", "float"])
def test_documented_example_builds_against_checked_in_code(use_float, tmp_path):
    """What the page tells a reader to do: build main.c against generated/paper_arm/."""
    folder = ROOT / "generated" / "paper_arm"
    if not (folder / "paper_arm_model.c").is_file():
        pytest.skip("generated/paper_arm/ is not checked in yet")
    defines = [define_float("paper_arm")] if use_float else []
    run_checked(["gcc", *FLAGS, *defines, f"-I{folder}", str(EXAMPLE), str(folder / "paper_arm_model.c"),
                 "-o", str(tmp_path / "example"), "-lm"])


@pytest.mark.skipif(shutil.which("make") is None, reason="make is not installed")
@pytest.mark.parametrize("use_float", [False, True], ids=["double", "float"])
def test_makefile_fragment_builds_the_example(use_float, generated_robots, tmp_path):
    """A project Makefile that includes docs/examples/talon_model.mk and uses only its
    variables, in both precisions."""
    generated = generated_robots(DEFAULT_ROBOT)
    (tmp_path / "Makefile").write_text(
        f"TALON_ROBOT := {generated.name}\n"
        f"TALON_MODEL_DIR := {generated.folder}\n"
        f"TALON_MODEL_USE_FLOAT := {int(use_float)}\n"
        f"include {MAKE_FRAGMENT}\n"
        f"CFLAGS := {' '.join(FLAGS)}\n"
        f"example: {EXAMPLE} $(TALON_MODEL_SRC)\n"
        f"\t$(CC) $(CFLAGS) $(TALON_MODEL_CFLAGS) $^ -o $@ $(TALON_MODEL_LDLIBS)\n")
    run_checked(["make", "-s", "CC=gcc", "example"], cwd=tmp_path)
    check_example_output(run_checked([str(tmp_path / "example")]).stdout, generated.python(), use_float)


def cmake_snippet() -> str:
    blocks = re.findall(r"```cmake\n(.*?)```", DOC_PAGE.read_text(), re.S)
    assert len(blocks) == 1, "the page should hold one CMake snippet"
    return blocks[0]


@pytest.mark.skipif(shutil.which("cmake") is None, reason="cmake is not installed")
@pytest.mark.parametrize("use_float", [False, True], ids=["double", "float"])
def test_cmake_snippet_builds_the_example(use_float, generated_robots, tmp_path):
    """The page's CMake snippet, verbatim, in a minimal project: the float define must reach
    main.c through the library's PUBLIC definitions."""
    generated = generated_robots(DEFAULT_ROBOT)
    (tmp_path / "docs" / "examples").mkdir(parents=True)
    shutil.copy(EXAMPLE, tmp_path / "docs" / "examples" / "main.c")
    (tmp_path / "CMakeLists.txt").write_text(
        "cmake_minimum_required(VERSION 3.13)\nproject(talon_example C)\n" + cmake_snippet())
    build = tmp_path / "build"
    run_checked(["cmake", "-S", str(tmp_path), "-B", str(build), f"-DTALON_MODEL_DIR={generated.folder}",
                 f"-DTALON_MODEL_USE_FLOAT={'ON' if use_float else 'OFF'}",
                 f"-DCMAKE_C_FLAGS={' '.join(FLAGS)}"])
    run_checked(["cmake", "--build", str(build)])
    check_example_output(run_checked([str(build / "example")]).stdout, generated.python(), use_float)
