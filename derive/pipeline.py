"""The whole pipeline for one robot: Robot -> Chain -> specs -> Programs -> files."""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

from . import casadi_model
from .codegen import render_module
from .control import ControlSymbols, wrap_law
from .control_spec import control_specs
from .dynamics import Dynamics
from .laws import all_laws
from .model import model_specs
from .robot import Robot
from .spec import Program, lower
from .symbolic import Graph, chain_from_robot


# Default control period of the generated controllers: LADRC with omega_c = 1000 needs about
# 1e-4 s (controllers.md, section 0); every controller shares it so that they compare fairly.
DEFAULT_SAMPLE_TIME = 1e-4
# Stand-in for an unlimited joint's torque limit (a literal the C can hold in float).
UNLIMITED_TORQUE = 1e30


@dataclass
class Result:
    robot: Robot
    programs: list[Program]                 # the model's functions
    files: dict[str, str | bytes]
    seconds: dict[str, float] = field(default_factory=dict)
    control_programs: list[Program] = field(default_factory=list)


def _lower_all(specs, graph, progress, timings) -> list[Program]:
    programs = []
    for spec in specs:
        progress(f"simplifying {spec.name}")
        t = time.perf_counter()
        programs.append(lower(spec, graph))
        timings[spec.name] = time.perf_counter() - t
    return programs


def derive_model(robot: Robot, progress=lambda message: None) -> tuple[list[Program], dict]:
    """Derive and lower every model function; returns the programs and the timings."""
    programs, _, timings = derive_all(robot, progress, controllers=False)
    return programs, timings


def derive_all(robot: Robot, progress=lambda message: None, controllers: bool = True):
    """Model and controller programs, derived on one graph so they share intermediates."""
    timings = {}
    start = time.perf_counter()
    chain = chain_from_robot(robot)
    graph = Graph()
    specs = model_specs(chain, graph)
    control = []
    if controllers:
        sym = ControlSymbols(robot.dof)
        dynamics = Dynamics(graph, chain, sym.q)
        limits = [j.limits.torque if math.isfinite(j.limits.torque) else UNLIMITED_TORQUE
                  for j in robot.joints]
        for law in all_laws(chain, graph, dynamics, sym):
            control += control_specs(robot.name, wrap_law(law, sym, limits, DEFAULT_SAMPLE_TIME), sym)
    timings["derive"] = time.perf_counter() - start
    programs = _lower_all(specs, graph, progress, timings)
    control_programs = _lower_all(control, graph, progress, timings)
    timings["total"] = time.perf_counter() - start
    return programs, control_programs, timings


def run(robot: Robot, progress=lambda message: None) -> Result:
    programs, control_programs, timings = derive_all(robot, progress)
    progress("writing code")
    files = render_module(robot.name, "model", f"dynamics and kinematics of {robot.name}",
                          programs, robot.dof, robot.source, robot.source_sha256)
    files.update(render_module(robot.name, "control", f"controllers of {robot.name}",
                               control_programs, robot.dof, robot.source, robot.source_sha256))
    progress("building CasADi functions")
    functions = casadi_model.model_functions(robot.name, programs)
    files[f"{robot.name}_model.casadi"] = casadi_model.serialize(robot.name, functions)
    return Result(robot, programs, files, timings, control_programs)
