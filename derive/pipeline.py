"""The whole pipeline for one robot: Robot -> Chain -> specs -> Programs -> files."""
from __future__ import annotations

import time
from dataclasses import dataclass, field

from . import casadi_model
from .codegen import render_module
from .model import model_specs
from .robot import Robot
from .spec import Program, lower
from .symbolic import Graph, chain_from_robot


@dataclass
class Result:
    robot: Robot
    programs: list[Program]
    files: dict[str, str | bytes]
    seconds: dict[str, float] = field(default_factory=dict)


def derive_model(robot: Robot, progress=lambda message: None) -> tuple[list[Program], dict]:
    """Derive and lower every model function; returns the programs and the timings."""
    timings = {}
    start = time.perf_counter()
    chain = chain_from_robot(robot)
    graph = Graph()
    specs = model_specs(chain, graph)
    timings["derive"] = time.perf_counter() - start
    programs = []
    for spec in specs:
        progress(f"simplifying {spec.name}")
        t = time.perf_counter()
        programs.append(lower(spec, graph))
        timings[spec.name] = time.perf_counter() - t
    timings["total"] = time.perf_counter() - start
    return programs, timings


def run(robot: Robot, progress=lambda message: None) -> Result:
    programs, timings = derive_model(robot, progress)
    progress("writing code")
    files = render_module(robot.name, "model", f"dynamics and kinematics of {robot.name}",
                          programs, robot.dof, robot.source, robot.source_sha256)
    progress("building CasADi functions")
    functions = casadi_model.model_functions(robot.name, programs)
    files[f"{robot.name}_model.casadi"] = casadi_model.serialize(robot.name, functions)
    return Result(robot, programs, files, timings)
