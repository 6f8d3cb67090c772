"""Test harness: derive a robot into a folder, import the generated Python by path, compile
the generated C into a shared library and call it through ctypes."""
from __future__ import annotations

import ctypes
import subprocess
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from talon_robotics.derive.codegen.render import write_files
from talon_robotics.derive.input.robot import EMBEDDED_ROBOTS, Robot, load_robot
from talon_robotics.derive.pipeline import Result, run
from talon_robotics.runtime.models import import_by_path

ROOT = Path(__file__).resolve().parents[2]
TEST_ROBOTS = sorted((ROOT / "tests" / "robots").glob("*.yaml"))
ALL_ROBOT_FILES = list(EMBEDDED_ROBOTS) + TEST_ROBOTS

STRICT_FLAGS = ["-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-Wdouble-promotion",
                "-Wconversion"]


@dataclass
class Generated:
    robot: Robot
    result: Result
    folder: Path

    @property
    def name(self) -> str:
        return self.robot.name

    def path(self, suffix: str) -> Path:
        return self.folder / f"{self.robot.name}_model{suffix}"

    def python(self):
        return import_by_path(self.path(".py"), f"{self.robot.name}_model")

    def specs(self) -> dict:
        return {p.spec.name: p.spec for p in self.result.programs}


def generate(robot: Robot, folder: Path, controllers=None) -> Generated:
    """controllers as derive's pipeline.run takes them: () derives the model alone, in about
    a third of the time, for a test that reads nothing of the control module."""
    result = run(robot, controllers=controllers)
    write_files(result.files, folder)
    return Generated(robot, result, folder)


def generate_file(path: Path, folder: Path, controllers=None) -> Generated:
    return generate(load_robot(path), folder, controllers)


def compile_shared(sources: list[Path], output: Path, flags=(), cc: str = "gcc") -> Path:
    command = [cc, *STRICT_FLAGS, "-O2", "-shared", "-fPIC", *flags,
               *map(str, sources), "-o", str(output), "-lm"]
    completed = subprocess.run(command, capture_output=True, text=True)
    if completed.returncode != 0:
        raise AssertionError(f"{' '.join(command)}\n{completed.stderr}")
    return output


def relative_error(actual, expected) -> float:
    """Norm-wise relative error max|a - e| / max|e| (absolute where e is all zero)."""
    actual, expected = np.asarray(actual, float), np.asarray(expected, float)
    scale = max(float(np.max(np.abs(expected))), 1e-12)
    return float(np.max(np.abs(actual - expected)) / scale)


#: The Result field that holds each generated module's programs.
MODULE_PROGRAMS = {"model": "programs", "control": "control_programs", "flight_control": "flight_programs",
                   "aerial_model": "aerial_programs"}
#: What a module's C function names start with after the robot's name.
MODULE_SYMBOLS = {"aerial_model": "_aerial"}


class CModule:
    """One generated C module ("model" or "control") of a robot through ctypes, in double or
    float.  Calls follow the generated Python: arrays (and dicts for structs) in and out.
    A struct is passed as a ctypes Structure with its fields' C types (<name>_real, or
    int32_t for integer fields), so the C's own layout and padding are used."""

    def __init__(self, generated: Generated, module: str = "model", single: bool = False, flags=()):
        self.name = generated.name
        self.prefix = generated.name + MODULE_SYMBOLS.get(module, "")
        self.real = ctypes.c_float if single else ctypes.c_double
        self.dtype = np.float32 if single else np.float64
        define = [f"-D{generated.name.upper()}_USE_FLOAT"] if single else []
        library = generated.folder / f"lib{generated.name}_{module}_{'float' if single else 'double'}.so"
        compile_shared([generated.folder / f"{generated.name}_{module}.c"], library, [*define, *flags])
        self.library = ctypes.CDLL(str(library))
        programs = getattr(generated.result, MODULE_PROGRAMS[module])
        self.specs = {p.spec.name: p.spec for p in programs}

    def __getattr__(self, function_name):
        if function_name not in self.__dict__.get("specs", {}):
            raise AttributeError(function_name)
        return lambda *args: self.call(function_name, *args)

    def call(self, function_name, *args):
        spec = self.specs[function_name]
        c_function = getattr(self.library, f"{self.prefix}_{function_name}")
        c_function.restype = None
        pointer = ctypes.POINTER(self.real)
        buffers, c_args = {}, []
        structs = {}
        for arg, value in zip(spec.inputs, args):
            if arg.shape == () and not arg.fields:
                c_args.append(self.real(float(value)))
                continue
            if arg.fields:
                structs[arg.name] = self._struct(arg, value)
                c_args.append(ctypes.byref(structs[arg.name]))
                continue
            flat = np.concatenate([np.ravel(value[f.name]) for f in arg.fields]) if arg.fields else np.ravel(value)
            assert flat.size == arg.size, f"{arg.name}: expected {arg.size} values"
            buffers[arg.name] = np.ascontiguousarray(flat, dtype=self.dtype)
            c_args.append(buffers[arg.name].ctypes.data_as(pointer))
        for arg in spec.outputs:
            if arg.fields and arg.name not in structs:
                structs[arg.name] = self._struct(arg, None)
                c_args.append(ctypes.byref(structs[arg.name]))
            elif not arg.fields and arg.name not in buffers:
                buffers[arg.name] = np.full(arg.size, np.nan, dtype=self.dtype)
                c_args.append(buffers[arg.name].ctypes.data_as(pointer))
        c_function(*c_args)
        results = [_read_struct(arg, structs[arg.name]) if arg.fields
                   else _unflatten(arg, buffers[arg.name].astype(np.float64)) for arg in spec.outputs]
        return results[0] if len(results) == 1 else tuple(results)

    def _struct(self, arg, value):
        """A ctypes instance of the struct argument, filled from a dict (NaN/-1 if None)."""
        members = []
        for f in arg.fields:
            scalar = ctypes.c_int32 if f.kind == "int" else self.real
            members.append((f.name, scalar * f.size if f.shape else scalar))
        instance = type(arg.struct, (ctypes.Structure,), {"_fields_": members})()
        for f in arg.fields:
            fill = -1 if f.kind == "int" else np.nan
            flat = np.full(f.size, fill) if value is None else np.ravel(value[f.name])
            assert flat.size == f.size, f"{arg.name}.{f.name}: expected {f.size} values"
            convert = int if f.kind == "int" else float
            if f.shape:
                getattr(instance, f.name)[:] = [convert(x) for x in flat]
            else:
                setattr(instance, f.name, convert(flat[0]))
        return instance


def _read_struct(arg, instance) -> dict:
    """A struct as the generated Python's dict: arrays of its shapes, ints for integer fields."""
    out = {}
    for f in arg.fields:
        value = getattr(instance, f.name)
        if f.shape:
            out[f.name] = np.array(list(value), dtype=np.int64 if f.kind == "int" else np.float64).reshape(f.shape)
        else:
            out[f.name] = int(value) if f.kind == "int" else float(value)
    return out


def _unflatten(arg, flat):
    if not arg.fields:
        return flat.reshape(arg.shape) if arg.shape else float(flat[0])
    out, start = {}, 0
    for f in arg.fields:
        chunk = flat[start:start + f.size]
        out[f.name] = chunk.reshape(f.shape).copy() if f.shape else float(chunk[0])
        start += f.size
    return out


def comparisons(model, ref, q, dq, ddq, tau):
    """(quantity, generated value, reference value) for one state."""
    C = model.coriolis_matrix(q, dq)
    return [
        ("M", model.mass_matrix(q), ref.mass_matrix(q)),
        ("C", C, ref.coriolis_matrix(q, dq)),
        ("C dq", C @ dq, ref.coriolis_times_dq(q, dq)),
        ("G", model.gravity_torque(q), ref.gravity_torque(q)),
        ("F", model.friction_torque(dq), ref.friction_torque(dq)),
        ("ID", model.inverse_dynamics(q, dq, ddq), ref.inverse_dynamics(q, dq, ddq)),
        ("FD", model.forward_dynamics(q, dq, tau), ref.forward_dynamics(q, dq, tau)),
        ("pose", model.end_effector_pose(q), ref.end_effector_pose(q)),
        ("J", model.jacobian(q), ref.jacobian(q)),
    ]
