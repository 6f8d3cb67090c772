"""The "c" backend: runtime/c/closed_loop.c compiled with the generated C of the controller
and of the plant into a shared library (gcc -O2, cached by content hash), called once per
run through ctypes.  The whole loop runs in C; Python only prepares the input arrays.

The parameter struct of a law is passed as a flat array of reals: every parameter is a
<name>_real, in the order of the Python dict of X_init.  The final state struct comes back
as raw bytes and is decoded with the C layout of its fields (<name>_real, or int32_t for the
integer counters and flags, which the Python dict of X_reset holds as ints), padding
included (the C reports the struct sizes, and a mismatch is an error, not a guess).

A float controller (a study's `embedded: {precision: float}`, docs/embedded.md) is compiled
apart: runtime/c/loop_controller.c, the robot's control.c and its model.c with
-D<ROBOT>_USE_FLOAT and every function of the robot's headers renamed by a -D macro
(talon_float_<name>), so that the double model of the plant links beside it unchanged.

The double parts call libm's sin, cos, exp and tanh (a double build's default), as the
generated Python's `math` does, so the two backends are the same arithmetic to the last bit
(tests/test_runtime.py); the float controller uses the generated C's own, as a
microcontroller does (docs/elementary-functions.md).
"""
from __future__ import annotations

import ctypes
import hashlib
import os
import re
import shutil
import subprocess
import time
from functools import lru_cache
from pathlib import Path

import numpy as np

from .loop import LoopInputs, LoopOutputs
from .models import RobotFiles, cache_folder

SOURCE = Path(__file__).resolve().parent / "c" / "closed_loop.c"
CONTROLLER = SOURCE.with_name("loop_controller.c")
FLOAT_PREFIX = "talon_float_"
CFLAGS = ["-O2", "-std=c99", "-fPIC", "-shared", "-fvisibility=hidden"]


def cflags() -> list[str]:
    """CFLAGS plus $TALON_CFLAGS (extra flags, e.g. for experiments; never -ffast-math if
    the backends are to agree)."""
    return CFLAGS + os.environ.get("TALON_CFLAGS", "").split()


def compiler() -> str | None:
    return os.environ.get("CC") or shutil.which("gcc") or shutil.which("cc")


def available() -> bool:
    return compiler() is not None


def flatten(fields: dict) -> np.ndarray:
    """A params/state dict as the flat array of its struct (fields in dict order)."""
    return np.concatenate([np.ravel(np.asarray(v, dtype=float)) for v in fields.values()])


def state_dtype(template: dict, real=np.float64) -> np.dtype:
    """The C layout of a state struct: int32 for integer fields, `real` (float64, or float32
    for a float build) for the others, in dict order, aligned as a C compiler lays a struct out."""
    formats = []
    for value in template.values():
        kind = np.int32 if np.asarray(value).dtype.kind in "iub" else real
        shape = np.shape(value)
        formats.append((kind, shape) if shape else kind)
    return np.dtype({"names": list(template), "formats": formats}, align=True)


def decode_state(raw: np.ndarray, template: dict, real=np.float64) -> dict:
    """The final state struct (raw bytes) as a dict with the shapes of template; integer
    fields as ints, the others as floats."""
    record = np.frombuffer(raw.tobytes(), dtype=state_dtype(template, real), count=1)[0]
    out = {}
    for name, value in template.items():
        field = np.array(record[name])
        if np.shape(value):
            out[name] = field.astype(np.int64 if field.dtype.kind == "i" else np.float64).reshape(np.shape(value))
        else:
            out[name] = int(field) if field.dtype.kind == "i" else float(field)
    return out


def unflatten(flat: np.ndarray, template: dict) -> dict:
    """The inverse of flatten, with the shapes (and float scalars) of template."""
    out, at = {}, 0
    for name, value in template.items():
        shape = np.shape(value)
        size = int(np.prod(shape)) if shape else 1
        chunk = flat[at:at + size]
        out[name] = float(chunk[0]) if not shape else chunk.reshape(shape).copy()
        at += size
    return out


def _controller_sources(robot: RobotFiles) -> list[Path]:
    return [CONTROLLER, robot.control(".c"), robot.model(".c")]    # the controller may call its own model


def header_functions(name: str, headers) -> list[str]:
    """The <name>_* functions declared in generated headers, sorted."""
    pattern = re.compile(rf"\b({re.escape(name)}_[a-z0-9_]+)\s*\(")
    return sorted({m for header in headers for m in pattern.findall(Path(header).read_text())})


def float_renames(robot: RobotFiles) -> list[str]:
    """-D<name>=talon_float_<name> for every function declared in the robot's generated
    headers: the float controller's copies of them, beside the plant's double ones."""
    names = header_functions(robot.name, (robot.control(".h"), robot.model(".h")))
    return [f"-D{name}={FLOAT_PREFIX}{name}" for name in names]


def build(robot: RobotFiles, law: str, plant: RobotFiles, dof: int, precision: str = "double") -> Path:
    """The shared library for (robot's law, plant), compiled unless cached; precision: the
    controller's (the plant is always double)."""
    defines = [f"-DROBOT={robot.name}", f"-DLAW={law}", f"-DPLANT={plant.name}", f"-DDOF={dof}",
               f'-DCONTROL_HEADER="{robot.name}_control.h"', f'-DPLANT_HEADER="{plant.name}_model.h"']
    includes = [f"-I{plant.folder}", f"-I{robot.folder}"]
    if precision == "float":
        single = [f"-D{robot.name.upper()}_USE_FLOAT", *float_renames(robot)]
        return compiled("closed_loop", f"{robot.name}-{law}-{plant.name}-float", [SOURCE, plant.model(".c")],
                        defines, includes, separate=[(s, single) for s in _controller_sources(robot)])
    sources = [SOURCE, plant.model(".c"), *_controller_sources(robot)]
    if robot.model(".c").resolve() == plant.model(".c").resolve():
        sources.pop()
    return compiled("closed_loop", f"{robot.name}-{law}-{plant.name}", sources, defines, includes)


def compiled(kind: str, stem: str, sources: list[Path], defines: list[str], includes: list[str],
             separate: list[tuple[Path, list[str]]] = ()) -> Path:
    """A shared library of `sources`, compiled once into the cache (named by a hash of the
    compiler, the flags, the defines and every source's bytes) and renamed into place, so a
    concurrent run never loads a half-written one.  separate: (source, extra defines) pairs,
    each compiled alone with those defines added (a float controller), then linked in."""
    digest = hashlib.sha256()
    for part in [compiler(), *cflags(), *defines, *[d for _, extra in separate for d in extra]]:
        digest.update(str(part).encode())
    for source in [*sources, *[s for s, _ in separate], *sorted(sources[0].parent.glob("*.h"))]:   # the loops' shared header too
        digest.update(source.read_bytes())
    library = cache_folder() / kind / f"{stem}-{digest.hexdigest()[:16]}.so"
    if not library.exists():
        library.parent.mkdir(parents=True, exist_ok=True)
        staging = library.with_suffix(f".tmp{os.getpid()}.so")
        objects = [staging.with_suffix(f".{i}.o") for i in range(len(separate))]
        try:
            for (source, extra), obj in zip(separate, objects):
                _compile(kind, [compiler(), *cflags(), *defines, *extra, *includes, "-c", str(source), "-o", str(obj)])
            _compile(kind, [compiler(), *cflags(), *defines, *includes, *map(str, sources), *map(str, objects),
                            "-o", str(staging), "-lm"])
        finally:
            for obj in objects:
                obj.unlink(missing_ok=True)
        os.replace(staging, library)
    return library


def _compile(kind: str, command: list[str]) -> None:
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(f"compiling the {kind.replace('_', ' ')} failed:\n{' '.join(command)}\n{result.stderr}")


_double_p = ctypes.POINTER(ctypes.c_double)


@lru_cache(maxsize=None)
def _load(path: Path):
    lib = ctypes.CDLL(str(path))
    lib.closed_loop_run.restype = ctypes.c_long
    lib.closed_loop_run.argtypes = [ctypes.c_long, ctypes.c_int, ctypes.c_double] + [ctypes.c_void_p] * 18
    lib.closed_loop_sizes.argtypes = [ctypes.POINTER(ctypes.c_int)] * 4
    return lib


def _sizes(lib) -> tuple[int, int, int, int]:
    values = [ctypes.c_int() for _ in range(4)]
    lib.closed_loop_sizes(*[ctypes.byref(v) for v in values])
    return tuple(v.value for v in values)


def _pointer(array: np.ndarray):
    return array.ctypes.data_as(_double_p)


def run_c(inputs: LoopInputs, robot: RobotFiles, law: str, plant: RobotFiles,
          state_template: dict, embedded=None) -> LoopOutputs:
    """The closed loop in C.  state_template: a state dict of the law (X_reset's output),
    only for its field names and shapes, to decode the final state.  embedded: the
    scenario's embedded.settings.Embedded (the controller's precision, the encoder, the
    delay, the torque resolution), or None; with it the outputs carry the controller's own
    torque and what it measured."""
    n, steps = len(inputs.q0), inputs.steps
    precision = embedded.precision if embedded else "double"
    lib = _load(build(robot, law, plant, n, precision))
    dof, params_reals, state_reals, real_bytes = _sizes(lib)
    real = {8: np.float64, 4: np.float32}[real_bytes]
    if real != {"double": np.float64, "float": np.float32}[precision]:
        raise RuntimeError(f"the {precision} build of {robot.name}_{law} has {real_bytes}-byte reals")
    params = flatten(inputs.params).astype(real)
    layout = state_dtype(state_template, real)
    if dof != n or params_reals != params.size or state_reals * real_bytes != layout.itemsize:
        raise RuntimeError(f"struct layout of {robot.name}_{law} does not match its Python dicts "
                           f"(C: {params_reals} params, {state_reals} state reals)")
    contiguous = lambda a: np.ascontiguousarray(a, dtype=float)   # noqa: E731
    arrays = [contiguous(a) for a in (inputs.q0, inputs.dq0, inputs.qr, inputs.dqr, inputs.ddqr,
                                      inputs.torque, inputs.noise_q, inputs.noise_dq,
                                      inputs.plant_limit, inputs.friction.as_array())]
    io = embedded.loop_array(n, inputs.dt) if embedded else None
    q_out = np.full((steps + 1, n), np.nan)
    dq_out = np.full((steps + 1, n), np.nan)
    tau_out = np.full((steps, n), np.nan)
    command = np.full((steps, n), np.nan) if embedded else None
    measured = np.full((steps, 2 * n), np.nan) if embedded else None
    state_out = np.zeros(layout.itemsize, dtype=np.uint8)
    address = lambda a: None if a is None else a.ctypes.data   # noqa: E731
    started, started_cpu = time.perf_counter(), time.thread_time()
    done = lib.closed_loop_run(steps, int(inputs.substeps), float(inputs.dt),
                               *[address(a) for a in [*arrays, params, io, q_out, dq_out, tau_out,
                                                      command, measured, state_out]])
    seconds, cpu_seconds = time.perf_counter() - started, time.thread_time() - started_cpu
    if done < 0:
        raise MemoryError("the closed loop could not allocate its controller")
    return LoopOutputs(q_out, dq_out, tau_out, decode_state(state_out, state_template, real), int(done), seconds,
                       command, measured, cpu_seconds)
