"""The whole pipeline for one robot: Robot -> Chain -> specs -> Programs -> files."""
from __future__ import annotations

import copy
import functools
import gc
import math
import multiprocessing
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .canonical import memoised_facts
from .codegen import program
from .codegen.module import Module
from .codegen.program import Program, lower
from .codegen.render import render_module
from .control import flight, gains, registry
from .control.law import ControlSymbols, domains, with_defaults, wrap_law
from .control.specs import control_specs
from .input.robot import Robot, RobotFileError
from .mechanics.aerial_model import aerial_constants, aerial_specs
from .mechanics.chain import chain_from_robot
from .mechanics.dynamics import Dynamics
from .mechanics.graph import Graph
from .mechanics.model import identification_specs, model_only_specs, shared_specs
from .mechanics.regressor import BaseParameters, base_parameters_json

# Default control period of the generated controllers: LADRC with omega_c = 1000 needs about
# 1e-4 s (docs/controllers.md); every controller shares it so that they compare fairly.
DEFAULT_SAMPLE_TIME = 1e-4
# derive's progress messages (one line each), e.g. print; quiet by default.
Progress = Callable[[str], None]
# Stand-in for an unlimited joint's torque limit (a literal the C can hold in float).
UNLIMITED_TORQUE = 1e30


@dataclass
class Result:
    robot: Robot
    programs: list[Program]                 # the model's functions
    files: dict[str, str | bytes]
    seconds: dict[str, float] = field(default_factory=dict)
    control_programs: list[Program] = field(default_factory=list)
    gain_sets: dict = field(default_factory=dict)           # GAIN_SETS of the control module
    input_gain_range: dict = field(default_factory=dict)    # INPUT_GAIN_RANGE
    warnings: list[str] = field(default_factory=list)       # one line each, without "derive: "
    flight_programs: list[Program] = field(default_factory=list)   # robots with a platform
    aerial_programs: list[Program] = field(default_factory=list)   # the coupled model (a platform)
    # run(jobs=2): the (name, operation counts) of the programs derived in the worker process,
    # None when run was asked not to count them (operation_counts=False)
    model_counts: list | None = None
    aerial_counts: list | None = None

    def operation_counts(self) -> list[tuple[str, dict]]:
        """(name, count_ops counts) of every program: the model's, the controllers', the flight
        controller's, then the coupled model's as "aerial <name>"."""
        if self.model_counts is None and not self.programs:     # run(jobs=2, operation_counts=False)
            raise ValueError("run(jobs=2, operation_counts=False) kept neither the model's programs "
                             "nor their operation counts")
        model = self.model_counts if self.model_counts is not None else _operation_counts(self.programs)
        aerial = self.aerial_counts if self.aerial_counts is not None else \
            _operation_counts(self.aerial_programs, "aerial ")
        return model + _operation_counts(self.control_programs + self.flight_programs) + aerial


@dataclass
class Derived:
    programs: list[Program]
    control_programs: list[Program]
    timings: dict[str, float]
    laws: list[tuple]                       # (name, label, title, in_paper) per law
    gain_sets: dict = field(default_factory=dict)
    input_gain_range: dict = field(default_factory=dict)
    tunable: dict = field(default_factory=dict)            # TUNABLE: law -> field -> bounds
    domains: dict = field(default_factory=dict)            # DOMAINS: law -> field -> domain
    warnings: list[str] = field(default_factory=list)
    base_parameters: BaseParameters | None = None           # the regressor's (docs/identification.md)


def without_cycle_collection(function):
    """Run function with Python's cyclic garbage collector paused (as it was, after).

    A derivation builds millions of short-lived sympy objects and almost no reference cycles
    (reference counting frees them), yet the collector's passes over the growing heap took a
    tenth of a 7-joint arm's derive; paused, the Panda's peak memory is the same (274 against
    272 MB).  Process-wide while it runs, like any gc.disable()."""
    @functools.wraps(function)
    def paused(*args, **kwargs):
        enabled = gc.isenabled()
        gc.disable()
        try:
            return function(*args, **kwargs)
        finally:
            if enabled:
                gc.enable()
    return paused


def _lower_all(specs, graph, progress, timings) -> list[Program]:
    programs = []
    for spec in specs:
        progress(f"simplifying {spec.name}")
        t = time.perf_counter()
        programs.append(lower(spec, graph))
        timings[spec.name] = time.perf_counter() - t
    return programs


# M(q) whose smallest eigenvalue is below this share of its largest diagonal entry is singular:
# some joint moves nothing (no mass, nor inertia about its axis), and every forward dynamics
# and controller would divide by zero.  Real arms sit far above it: over 256 random poses the
# least ratio is 1e-2 for the paper arm, 1e-3 for the Panda, 4e-5 for the UR5.
SINGULAR_MASS_MATRIX = 1e-12
MASS_MATRIX_SAMPLES = 256


def check_mass_matrix(robot: Robot, program: Program) -> None:
    """M(q) positive definite at random points of the joint-limit box, else one
    RobotFileError naming the joints of the null vector: one joint that moves nothing, or
    several whose motions combine to move nothing (dependent axes with only massless links
    between them: two coaxial revolute joints, two parallel prismatic ones)."""
    low, high = gains.joint_box(robot)
    q = np.random.default_rng(0).uniform(low, high, (MASS_MATRIX_SAMPLES, robot.dof))
    M = gains.numeric(program)(q).reshape(-1, robot.dof, robot.dof)
    eigenvalues, vectors = np.linalg.eigh(M)
    scale = np.maximum(np.max(np.abs(np.diagonal(M, axis1=1, axis2=2)), axis=1), np.finfo(float).tiny)
    singular = np.flatnonzero(~(eigenvalues[:, 0] > SINGULAR_MASS_MATRIX * scale))
    if not singular.size:
        return
    k = singular[0]
    null = np.abs(vectors[k][:, 0])
    # the eigenvector of a (near) zero eigenvalue is exact to about eps ||M|| / (the next
    # eigenvalue): far below this share of its largest entry
    involved = [int(i) for i in np.flatnonzero(null > 1e-6 * null.max())]
    urdf = robot.dh == "urdf"
    names = [robot.joints[i].name if urdf else f"joints[{i}]" for i in involved]
    at = f"M(q) is singular at q = ({', '.join(f'{x:.3g}' for x in q[k])})"
    if len(involved) == 1:
        along = "along" if getattr(robot.joints[involved[0]], "type", "revolute") == "prismatic" else "about"
        raise RobotFileError(robot.source, f"joint {names[0]}" if urdf else names[0],
                             f"moves no mass and no inertia {along} its axis ({at}): give the link it "
                             "drives, or one after it, a mass or an inertia")
    raise RobotFileError(robot.source, ("joints " if urdf else "") + ", ".join(names),
                         f"their motions combine to move no mass ({at}): only massless links lie between "
                         "them and their axes are dependent (two coaxial revolute or two parallel prismatic "
                         "joints, say): give a link between them a mass or an inertia, or make one of them fixed")


def derive_model(robot: Robot, progress: Progress = lambda message: None) -> tuple[list[Program], dict[str, float]]:
    """Derive and lower every model function; returns the programs and the timings."""
    derived = derive_all(robot, progress, controllers=())
    return derived.programs, derived.timings


@without_cycle_collection
@memoised_facts()
def derive_aerial(robot: Robot, progress: Progress = lambda message: None,
                  timings: dict | None = None) -> list[Program]:
    """The coupled platform + arm model's programs (a robot with a platform), on a graph of
    their own; timings gets "aerial_derive" and "aerial_<function>"."""
    timings = {} if timings is None else timings
    start = time.perf_counter()
    graph = Graph()
    specs = aerial_specs(chain_from_robot(robot), robot.platform, graph)
    timings["aerial_derive"] = time.perf_counter() - start
    lowered = {}
    programs = _lower_all(specs, graph, lambda message: progress(f"{message} (aerial)"), lowered)
    timings.update({f"aerial_{name}": seconds for name, seconds in lowered.items()})
    timings["aerial_total"] = time.perf_counter() - start
    return programs


def aerial_module(robot: Robot, programs: list[Program]) -> Module:
    return Module(robot.name, "aerial_model", f"coupled dynamics of {robot.name}'s platform and arm "
                  "(Pinocchio's free-flyer conventions)", tuple(programs), robot.dof + 6,
                  constants=aerial_constants(robot), symbol_prefix=f"{robot.name}_aerial")


def torque_limits(robot: Robot) -> list[float]:
    return [j.limits.torque if math.isfinite(j.limits.torque) else UNLIMITED_TORQUE for j in robot.joints]


@dataclass
class _Symbolic:
    """What the model's stage and the controllers' stage both read, derived symbolically
    once, before any lowering (and before a worker process forks, run(jobs=2)): the chain,
    its Dynamics, and M, C and G (specs: shared_specs).  The laws extend graph; model_graph
    is a copy of it as it stands here, which the model's stage copies again and extends
    with the model's other specs and the identification's (_identified), so that neither
    stage sees the other's intermediates, in one process or in two."""
    chain: object
    graph: Graph
    sym: ControlSymbols
    dynamics: Dynamics
    specs: list
    entries: list
    model_graph: Graph


def _symbolic(robot: Robot, controllers: Sequence[str] | None) -> _Symbolic:
    chain = chain_from_robot(robot)
    graph = Graph()
    sym = ControlSymbols(robot.dof)
    dynamics = Dynamics(graph, chain, sym.q)     # the model's and the controllers' (the same q)
    specs = shared_specs(chain, graph, dynamics)
    entries = registry.laws() if controllers is None else [registry.get(name) for name in controllers]
    return _Symbolic(chain, graph, sym, dynamics, specs, entries, graph.copy())


def _identified(s: _Symbolic) -> tuple[list, BaseParameters, Graph]:
    """Every model spec (s.specs, then model_only_specs and the identification's), the base
    parameters, and the graph to lower the model's specs on: a copy of s.model_graph, on
    which the specs after s.specs are derived.  Their intermediates are numbered after M, C
    and G's, as the laws' (on s.graph) are, whichever is built first and in whichever process
    (run(jobs=2) derives these in the worker while this process builds the laws, or here
    after them should the worker fail)."""
    graph = s.model_graph.copy()
    dynamics = copy.copy(s.dynamics)     # its state (links, bodies, composites) is only read
    dynamics.g = graph
    later = model_only_specs(s.chain, graph, dynamics)
    identification, base = identification_specs(dynamics)
    return s.specs + later + identification, base, graph


def _wrapped_laws(robot: Robot, s: _Symbolic) -> list[tuple]:
    """(registry entry, wrapped law) per law, built on the model's graph and dynamics."""
    limits = torque_limits(robot)
    with program.as_built():    # the laws' conditions depend on their inputs: undecidable
        return [(entry, wrap_law(entry.build(s.chain, s.graph, s.dynamics, s.sym), s.sym, limits, DEFAULT_SAMPLE_TIME))
                for entry in s.entries]


def _checked_ranges(robot: Robot, mass_matrix: Program, gravity: Program, want_ranges: bool,
                    progress: Progress, timings: dict) -> gains.RobotRanges | None:
    """check_mass_matrix, then (for controllers) what the gains read of the robot."""
    check_mass_matrix(robot, mass_matrix)
    if not want_ranges:
        return None
    progress("robot-aware default gains")
    t = time.perf_counter()
    ranges = gains.robot_ranges(robot, mass_matrix, gravity)
    timings["gains"] = time.perf_counter() - t
    return ranges


def _add_controllers(robot: Robot, s: _Symbolic, wrapped, ranges: gains.RobotRanges, derived: Derived,
                     progress: Progress) -> None:
    """The robot-aware gains from ranges, then every law's specs with them, lowered."""
    t = time.perf_counter()
    design = gains.design(ranges, torque_limits(robot), DEFAULT_SAMPLE_TIME)
    derived.gain_sets = gains.gain_sets([law for _, law in wrapped], design)
    derived.input_gain_range = gains.input_gain_range(ranges)
    derived.domains = {law.name: domains(law.params) for _, law in wrapped}
    derived.tunable = registry.tunable_bounds([entry for entry, _ in wrapped], derived.gain_sets["robot"],
                                              derived.domains)
    derived.warnings = gains.input_gain_warnings(robot.name, derived.gain_sets, ranges)
    derived.timings["gains"] = derived.timings.get("gains", 0.0) + time.perf_counter() - t
    control = []
    for entry, law in wrapped:   # X_init returns the robot set
        control += control_specs(robot.name, with_defaults(law, derived.gain_sets["robot"][law.name]), s.sym)
        derived.laws.append((entry.name, entry.label, law.title, entry.in_paper))
    derived.control_programs = _lower_all(control, s.graph, progress, derived.timings)


@without_cycle_collection
@memoised_facts()
def derive_all(robot: Robot, progress: Progress = lambda message: None,
               controllers: Sequence[str] | None = None) -> Derived:
    """Model and controller programs, derived on one graph so they share intermediates.
    controllers: law names (registry order is kept), None for every registered law."""
    timings = {}
    start = time.perf_counter()
    s = _symbolic(robot, controllers)
    specs, base, model_graph = _identified(s)
    wrapped = _wrapped_laws(robot, s)
    timings["derive"] = time.perf_counter() - start
    programs = _lower_all(specs, model_graph, progress, timings)
    by_name = {p.spec.name: p for p in programs}
    ranges = _checked_ranges(robot, by_name["mass_matrix"], by_name["gravity_torque"], bool(wrapped),
                             progress, timings)
    derived = Derived(programs, [], timings, [], base_parameters=base)
    if wrapped:
        _add_controllers(robot, s, wrapped, ranges, derived, progress)
    timings["total"] = time.perf_counter() - start
    return derived


def model_module(robot: Robot, programs, base: BaseParameters) -> Module:
    return Module(robot.name, "model", f"dynamics and kinematics of {robot.name}", tuple(programs), robot.dof,
                  constants=(("BASE_PARAMETERS", base.count), ("BASE_PARAMETER_NAMES", list(base.names))))


def model_files(robot: Robot, programs, base: BaseParameters) -> dict[str, str | bytes]:
    """The model module's files and <robot>_base_parameters.json."""
    files = render_module(model_module(robot, programs, base), robot.source, robot.source_sha256)
    files[f"{robot.name}_base_parameters.json"] = base_parameters_json(robot.name, base)
    return files


def control_module(robot: Robot, d: Derived) -> Module:
    constants = (("GAIN_SETS", d.gain_sets), ("INPUT_GAIN_RANGE", d.input_gain_range),
                 ("TUNABLE", d.tunable), ("DOMAINS", d.domains))
    return Module(robot.name, "control", f"controllers of {robot.name}", tuple(d.control_programs),
                  robot.dof, tuple(d.laws), constants)


def _operation_counts(programs, label: str = "") -> list[tuple[str, dict]]:
    return [(label + p.spec.name, p.ops) for p in programs]


@without_cycle_collection
@memoised_facts()
def run(robot: Robot, progress: Progress = lambda message: None,
        controllers: Sequence[str] | None = None, jobs: int = 1, operation_counts: bool = True) -> Result:
    """controllers: law names to generate (None: every registered law).  jobs: 2 (or more)
    derives the model's functions in a second process (Linux: forked) while this one derives
    the controllers; the files are the same, but Result.programs and aerial_programs are then
    empty and their operation counts come back instead (Result.operation_counts), unless
    operation_counts is False (`derive -q`, which lists none: counting walks every program,
    some hundredths of a second of the worker's half).  A fork copies only the calling
    thread: a program running other threads should keep to jobs=1 (derive's default there)."""
    # the flight controller first: rotors that cannot fly the robot fail before the long part
    flight_control = flight.flight_module(robot, progress) if robot.platform is not None else None

    def files_of_this_process(d: Derived) -> dict:
        """The controllers' and the flight controller's files."""
        progress("writing code")
        files = {}
        for module in ([control_module(robot, d)] if d.laws else []) + ([flight_control] if flight_control else []):
            files.update(render_module(module, robot.source, robot.source_sha256))
        return files

    programs, aerial_programs, model_counts, aerial_counts = [], [], None, None
    if jobs > 1 and can_fork():      # the model's files come back from the worker, written
        d, files, model_counts, aerial_counts = _derive_forked(robot, progress, controllers, files_of_this_process,
                                                               operation_counts)
    else:
        d = derive_all(robot, progress, controllers)
        programs = d.programs
        if robot.platform is not None:   # the coupled model beside the fixed-base one
            aerial_programs = derive_aerial(robot, progress, d.timings)
            d.timings["total"] += d.timings["aerial_total"]
        files = files_of_this_process(d)
        files.update(model_files(robot, programs, d.base_parameters))
        if aerial_programs:
            files.update(render_module(aerial_module(robot, aerial_programs), robot.source, robot.source_sha256))
    flight_programs = list(flight_control.programs) if flight_control is not None else []
    return Result(robot, programs, dict(sorted(files.items())), d.timings, d.control_programs, d.gain_sets,
                  d.input_gain_range, d.warnings, flight_programs, aerial_programs,
                  model_counts=model_counts, aerial_counts=aerial_counts)


def can_fork() -> bool:
    """run(jobs=2) forks on Linux only (fork is unsafe with macOS's system libraries and
    absent on Windows); elsewhere it derives in one process."""
    return sys.platform.startswith("linux") and "fork" in multiprocessing.get_all_start_methods()


def _model_stage(robot: Robot, s: _Symbolic, counted: bool, progress: Progress, send) -> None:
    """The model's half of a derivation, given M, C and G: derive the model's other functions,
    the regressor and the base parameters (_identified), lower every model function, render
    the model's (and the coupled model's) files and send ("files", files, timings, model
    counts, aerial counts, base parameters; the counts None unless counted).  Lowering reads
    only the definitions a function needs, so it gives the same programs on any graph that
    holds them."""
    timings = {}
    specs, base, graph = _identified(s)
    programs = _lower_all(specs, graph, progress, timings)
    files = model_files(robot, programs, base)
    aerial = []
    if robot.platform is not None:
        aerial = derive_aerial(robot, progress, timings)
        files.update(render_module(aerial_module(robot, aerial), robot.source, robot.source_sha256))
    counts = (_operation_counts(programs), _operation_counts(aerial, "aerial ")) if counted else (None, None)
    send(("files", files, timings, *counts, base))


def _serve(stage, connection) -> None:
    """A worker's body: the stage's messages down the pipe, or ("error", traceback)."""
    try:
        stage(connection.send)
    except BaseException:   # noqa: BLE001  (the parent redoes the stage and raises it itself)
        connection.send(("error", traceback.format_exc()))
    finally:
        connection.close()


def _derive_forked(robot: Robot, progress: Progress, controllers, files_of_this_process, counted: bool = True):
    """derive_all and every file, the model's half in a forked worker (_model_stage) while
    this process checks M, takes the gains' ranges (lowering mass_matrix and gravity_torque
    for them, as the worker does again for the model's files: a few hundredths of a second
    outside the worker's half, the longer one), builds the laws and their programs, and
    renders its own files (files_of_this_process(derived)) before it waits for the worker's.
    Should the worker fail (or die), its half runs again here, so that its error is raised as
    derive_all's."""
    timings = {}
    start = time.perf_counter()
    s = _symbolic(robot, controllers)
    stage = functools.partial(_model_stage, robot, s, counted)
    context = multiprocessing.get_context("fork")
    receive, send = context.Pipe(duplex=False)
    worker = context.Process(target=_serve, args=(functools.partial(stage, progress), send), daemon=True)
    worker.start()
    send.close()

    def worker_result():
        try:
            received = receive.recv()
        except EOFError:
            received = ("error", "the worker ended without a message")
        if received[0] != "error":
            return received
        worker.kill()
        inline = []
        stage(lambda message: None, inline.append)      # raises the worker's error here
        return inline[0]

    try:
        wanted = ("mass_matrix", "gravity_torque") if s.entries else ("mass_matrix",)
        lowered = {p.spec.name: p for p in _lower_all([spec for spec in s.specs if spec.name in wanted],
                                                      s.graph, lambda message: None, {})}
        ranges = _checked_ranges(robot, lowered["mass_matrix"], lowered.get("gravity_torque"), bool(s.entries),
                                 progress, timings)
        wrapped = _wrapped_laws(robot, s)
        timings["derive"] = time.perf_counter() - start
        derived = Derived([], [], timings, [])
        if wrapped:
            _add_controllers(robot, s, wrapped, ranges, derived, progress)
        files = files_of_this_process(derived)
        _, worker_files, stage_timings, model_counts, aerial_counts, derived.base_parameters = worker_result()
        files.update(worker_files)
        timings.update((k, v) for k, v in stage_timings.items() if k != "gains")
    finally:
        if worker.is_alive():
            worker.kill()
        worker.join()
    timings["total"] = time.perf_counter() - start     # both halves, the coupled model's too
    return derived, files, model_counts, aerial_counts
