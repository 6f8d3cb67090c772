"""The whole pipeline for one robot: Robot -> Chain -> specs -> Programs -> files."""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

from .codegen.module import Module
from .codegen.program import Program, lower
from .codegen.render import render_module
from .control import registry
from .control.law import ControlSymbols, wrap_law
from .control.specs import control_specs
from .input.robot import Robot
from .mechanics.chain import chain_from_robot
from .mechanics.dynamics import Dynamics
from .mechanics.graph import Graph
from .mechanics.model import model_specs

# Default control period of the generated controllers: LADRC with omega_c = 1000 needs about
# 1e-4 s (docs/controllers.md); every controller shares it so that they compare fairly.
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
    programs, _, timings, _ = derive_all(robot, progress, controllers=False)
    return programs, timings


def derive_all(robot: Robot, progress=lambda message: None, controllers: bool = True):
    """Model and controller programs, derived on one graph so they share intermediates, and
    the laws as (name, label, title, in_paper)."""
    timings = {}
    start = time.perf_counter()
    chain = chain_from_robot(robot)
    graph = Graph()
    specs = model_specs(chain, graph)
    control, laws = [], []
    if controllers:
        sym = ControlSymbols(robot.dof)
        dynamics = Dynamics(graph, chain, sym.q)
        limits = [j.limits.torque if math.isfinite(j.limits.torque) else UNLIMITED_TORQUE
                  for j in robot.joints]
        for entry in registry.laws():
            law = wrap_law(entry.build(chain, graph, dynamics, sym), sym, limits, DEFAULT_SAMPLE_TIME)
            control += control_specs(robot.name, law, sym)
            laws.append((entry.name, entry.label, law.title, entry.in_paper))
    timings["derive"] = time.perf_counter() - start
    programs = _lower_all(specs, graph, progress, timings)
    control_programs = _lower_all(control, graph, progress, timings)
    timings["total"] = time.perf_counter() - start
    return programs, control_programs, timings, laws


def run(robot: Robot, progress=lambda message: None) -> Result:
    programs, control_programs, timings, laws = derive_all(robot, progress)
    progress("writing code")
    modules = (Module(robot.name, "model", f"dynamics and kinematics of {robot.name}", tuple(programs), robot.dof),
               Module(robot.name, "control", f"controllers of {robot.name}", tuple(control_programs), robot.dof,
                      tuple(laws)))
    files = {}
    for module in modules:
        files.update(render_module(module, robot.source, robot.source_sha256))
    return Result(robot, programs, files, timings, control_programs)
