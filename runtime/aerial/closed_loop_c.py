"""The "c" backend of coupled runs: runtime/c/aerial_loop.c compiled with the generated C of
the arm's controller, the flight controller and the coupled model into a shared library
(cached by content hash, as runtime/closed_loop_c.py does for the fixed-base loop)."""
from __future__ import annotations

import ctypes
import time
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..closed_loop_c import _pointer, compiled, decode_state, flatten, state_dtype
from ..models import RobotFiles
from .loop import AerialInputs, AerialOutputs

SOURCE = Path(__file__).resolve().parent.parent / "c" / "aerial_loop.c"


def build(robot: RobotFiles, law: str, dof: int, outputs: int) -> Path:
    defines = [f"-DROBOT={robot.name}", f"-DLAW={law}", f"-DDOF={dof}", f"-DOUTPUTS={outputs}",
               f'-DCONTROL_HEADER="{robot.name}_control.h"',
               f'-DAERIAL_HEADER="{robot.name}_aerial_model.h"',
               f'-DFLIGHT_HEADER="{robot.name}_flight_control.h"']
    sources = [SOURCE, robot.aerial_model(".c"), robot.control(".c"), robot.flight_control(".c"), robot.model(".c")]
    return compiled("aerial_loop", f"{robot.name}-{law}", sources, defines, [f"-I{robot.folder}"])


_double_p = ctypes.POINTER(ctypes.c_double)


@lru_cache(maxsize=None)
def _load(path: Path):
    lib = ctypes.CDLL(str(path))
    lib.aerial_loop_run.restype = ctypes.c_long
    lib.aerial_loop_run.argtypes = [ctypes.c_long, ctypes.c_int, ctypes.c_int, ctypes.c_double] + [_double_p] * 20
    lib.aerial_loop_sizes.argtypes = [ctypes.POINTER(ctypes.c_int)] * 5
    return lib


def run_c(inputs: AerialInputs, robot: RobotFiles, law: str, flight, state_template: dict) -> AerialOutputs:
    arm = inputs.arm
    n, steps = len(arm.q0), arm.steps
    lib = _load(build(robot, law, n, flight.outputs))
    sizes = [ctypes.c_int() for _ in range(5)]
    lib.aerial_loop_sizes(*[ctypes.byref(s) for s in sizes])
    dof, params_reals, state_reals, flight_reals, real_bytes = (s.value for s in sizes)
    params, flight_params = flatten(arm.params), flatten(flight.params)
    layout = state_dtype(state_template)
    if real_bytes != 8 or dof != n or params_reals != params.size or flight_reals != flight_params.size \
            or state_reals * real_bytes != layout.itemsize:
        raise RuntimeError(f"struct layout of {robot.name}_{law} or of its flight controller does not match "
                           "the Python dicts (or the build is not double precision)")
    contiguous = lambda a: np.ascontiguousarray(a, dtype=float)   # noqa: E731
    setpoint = np.concatenate([inputs.hover, [inputs.yaw]])
    allocation = contiguous(flight.allocation) if flight.has_rotors else None
    arrays = [contiguous(a) for a in (inputs.q0, inputs.v0, arm.qr, arm.dqr, arm.ddqr, arm.torque, arm.noise_q,
                                      arm.noise_dq, arm.plant_limit, arm.friction.as_array(), params,
                                      flight_params, inputs.wind)]
    q_out = np.full((steps + 1, 7 + n), np.nan)
    v_out = np.full((steps + 1, 6 + n), np.nan)
    tau_out = np.full((steps, n), np.nan)
    thrust_out = np.full((steps, flight.outputs), np.nan)
    state_out = np.zeros(state_reals)
    pointers = [_pointer(a) for a in arrays] + [_pointer(allocation) if allocation is not None else None,
                                                 _pointer(contiguous(setpoint))]
    started = time.perf_counter()
    done = lib.aerial_loop_run(steps, int(arm.substeps), int(inputs.flight_every), float(arm.dt), *pointers, _pointer(q_out), _pointer(v_out),
                               _pointer(tau_out), _pointer(thrust_out), _pointer(state_out))
    seconds = time.perf_counter() - started
    return AerialOutputs(q_out, v_out, tau_out, thrust_out, decode_state(state_out, state_template), int(done), seconds)
