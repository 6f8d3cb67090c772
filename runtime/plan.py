"""A study checked against its robot and made runnable: the generated code of the robot (and
of the plant), the controllers, their parameters per gain set, and one Scenario per variant.
Every check that needs the robot (joint count, controller and gain names) happens here,
before anything runs or is written."""
from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import yaml

from .. import fields as f
from ..domains import Domain
from . import gains as gain_sets
from . import rbf_layout, references
from .embedded.settings import Embedded, parse_embedded
from .models import (
    DeriveError,
    RobotFiles,
    derived,
    embedded,
    is_embedded,
    laws,
    platform_data,
    python_control,
    robot_data,
)
from .scenarios import Scenario
from .study import Study, StudyFileError, Variant, disturbances


@dataclass(frozen=True)
class Plan:
    study: Study
    robot: RobotFiles                 # whose generated controllers run
    dof: int
    laws: tuple                       # controller names, in the study's order
    params: dict                      # gain set -> law -> parameter dict (X_init() with the set applied)
    scenarios: tuple                  # one Scenario per variant (or the study itself)
    notes: tuple = ()                 # one line each, said on the console and in the report

    @property
    def gain_sets(self) -> tuple:
        return tuple(self.params)


def resolve(study: Study) -> Plan:
    fail = _failer(study)
    robot = robot_files(study, study.robot, "robot")
    n = robot_data(robot.robot_file).dof
    names = _controllers(study, robot, fail)
    for law in study.overrides:
        if law not in names:
            raise StudyFileError("--set", law, f"not a controller of this study ({', '.join(names)})")
    choices = _gain_choices(study, fail)
    params = {label: {law: _params(study, robot, law, choice, fail) for law in names} for label, choice in choices}
    scenarios = tuple(_scenario(study, robot, n, v, fail) for v in (study.variants or (None,)))
    if study.platform is not None:
        scenarios = _aerial_scenarios(study, robot, scenarios[0], fail)
    _check_rbf_layouts(study, robot, n, choices, params, scenarios)
    return Plan(study, robot, n, names, params, scenarios, _notes(study, robot, names, params))


def _embedded(study: Study, robot: RobotFiles, variant: Variant | None, prefix: str, fail) -> Embedded | None:
    """The scenario's embedded settings: the study's section with the variant's changes."""
    if variant is None or not variant.embedded:
        settings = study.embedded
    else:
        try:
            settings = parse_embedded(variant.embedded, f"{prefix}embedded", study.embedded or Embedded())
        except f.Invalid as exc:
            fail(exc.field, exc.message)
    if settings is None:
        return None
    if study.platform is not None:
        fail("embedded", "the coupled runs on a platform do not model the microcontroller yet (docs/embedded.md)")
    if settings.encoder_counts:
        joints = yaml.safe_load(robot.robot_file.read_text())["joints"]
        prismatic = [i + 1 for i, j in enumerate(joints) if j.get("type", "revolute") == "prismatic"]
        if prismatic:
            fail(f"{prefix}embedded.encoder_counts", f"counts per revolution: joint {prismatic[0]} is prismatic "
                 "(an encoder in m is not modelled)")
    return settings


def _notes(study: Study, robot: RobotFiles, names, params) -> tuple:
    """The robot gain set is derived for the generated sample time (its bandwidth caps): a
    study at another period is told so, once."""
    if "robot" not in params or not names:
        return ()
    designed = float(gain_sets.named(robot, names[0], "robot")["dt"])
    if math.isclose(designed, study.dt, rel_tol=1e-9):
        return ()
    return (f"the robot gain set was derived for dt = {designed:g} s and this study runs at dt = "
            f"{study.dt:g} s: its sample-time caps do not hold at this period (docs/gains.md)",)


def _failer(study: Study):
    def fail(field_name: str, message: str):
        raise StudyFileError(study.source, field_name, message)
    return fail


def robot_files(study: Study, name: str, where: str) -> RobotFiles:
    """An embedded robot by name (its generated/ folder), or a robot file of the user's,
    derived into the cache."""
    if is_embedded(name):
        robot = embedded(name)
        if not robot.model(".py").exists():
            raise StudyFileError(study.source, where, f"the generated code of {name} is not in {robot.folder}: "
                                 f"run `derive` in {Path.cwd()} (it writes generated/{name}/), or set "
                                 "TALON_GENERATED to a generated/ folder")
        return robot
    path = study.path(name)
    if not path.is_file():
        raise StudyFileError(study.source, where, f"no robot file {str(path)!r} (nor an embedded robot of that "
                             f"name: {', '.join(p.stem for p in sorted(embedded('x').robot_file.parent.glob('*.yaml')))})")
    try:
        return derived(path)
    except DeriveError as exc:
        raise StudyFileError(study.source, where, f"derive refused {path}: {_strip_staging(str(exc), path)}") from None


def _strip_staging(message: str, path: Path) -> str:
    """derive's error names the cache copy it was given; name the user's file instead."""
    head, sep, rest = message.partition(f"{path.name}: ")
    return f"{path}: {rest}" if sep else message


def _controllers(study: Study, robot: RobotFiles, fail) -> tuple:
    known = list(laws(robot))
    if study.controllers is None:
        return tuple(known)
    for name in study.controllers:
        if name not in known:
            close = difflib.get_close_matches(name, known, n=1)
            fail(f"controllers.{name}", f"unknown controller{f' (did you mean {close[0]!r}?)' if close else ''}; "
                 f"{robot.name} has {', '.join(known)}")
    return tuple(study.controllers)


def _gain_choices(study: Study, fail):
    """(label, choice) per entry of `gains`: a named set, or a gains file (label: its stem)."""
    out, seen = [], set()
    for i, choice in enumerate(study.gains):
        where = f"gains[{i}]" if len(study.gains) > 1 else "gains"
        if is_gains_file(choice):
            path = study.path(choice)
            label = path.stem
            overrides = load_gains_file(path, study.source, where)
            choice = ("file", path, overrides)
        elif choice not in gain_sets.NAMES:
            close = difflib.get_close_matches(choice, gain_sets.NAMES, n=1)
            fail(where, f"unknown gain set {choice!r}{f' (did you mean {close[0]!r}?)' if close else ''}; "
                 f"expected {', '.join(gain_sets.NAMES)} or a gains file (.yaml)")
        else:
            label = choice
        if label in seen:
            fail(where, f"the gain set {label!r} is listed twice")
        seen.add(label)
        out.append((label, choice))
    return out


def is_gains_file(choice: str) -> bool:
    return choice.endswith((".yaml", ".yml")) or "/" in choice


def load_gains_file(path: Path, source: str, where: str) -> dict:
    """A gains file: law -> {field: value}, the format of a study's `controllers:` mapping."""
    from .. import fields as f
    from .study import _overrides  # one parser for both places
    try:
        data = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise StudyFileError(source, where, f"cannot read the gains file {path}: {exc.strerror or exc}") from None
    except yaml.YAMLError as exc:
        raise StudyFileError(path, "", f.yaml_message(exc)) from None
    if not isinstance(data, dict) or not data:
        raise StudyFileError(path, "", f"expected a mapping controller -> {{field: value}}, got {f.found(data)}")
    try:
        return {str(law): _overrides(values, str(law)) for law, values in data.items()}
    except f.Invalid as exc:
        raise StudyFileError(path, exc.field, exc.message) from None


def _params(study: Study, robot: RobotFiles, law: str, choice, fail) -> dict:
    """X_init() with the gain set applied, then the study's overrides, the sample time last;
    every gain given is checked against its domain (DOMAINS of the control module)."""
    domains = getattr(python_control(robot), "DOMAINS", {}).get(law, {})
    if isinstance(choice, tuple):                       # a gains file on top of the robot set
        _, path, overrides = choice
        params = gain_sets.named(robot, law, "robot")
        unknown = [name for name in overrides if name not in laws(robot)]
        if unknown:
            raise StudyFileError(path, unknown[0], f"unknown controller; {robot.name} has {', '.join(laws(robot))}")
        params = apply_overrides(params, overrides.get(law, {}), law, lambda w, m: StudyFileError(path, w, m),
                                 domains=domains)
    else:
        params = gain_sets.named(robot, law, choice)
    params = apply_overrides(params, (study.controllers or {}).get(law, {}), law,
                             lambda w, m: StudyFileError(study.source, f"controllers.{w}", m), domains=domains)
    params = apply_overrides(params, study.overrides.get(law, {}), law,
                             lambda w, m: StudyFileError("--set", w, m), domains=domains)
    params["dt"] = study.dt           # the controller's discretisation follows the period
    return params


def _check_rbf_layouts(study: Study, robot: RobotFiles, n: int, choices: list, params: dict, scenarios) -> None:
    """Every RBF layer (BFASMC-NN's) can be evaluated in the precision each scenario runs its
    controller in (runtime/rbf_layout.py); the error names where the layout was last set."""
    precisions = sorted({s.embedded.precision if s.embedded is not None else "double" for s in scenarios},
                        key=lambda p: rbf_layout.LIMIT[p])
    for label, choice in choices:
        for law, values in params[label].items():
            if not rbf_layout.has_layer(values):
                continue
            nodes = len(getattr(python_control(robot), f"{law}_reset")(values, np.zeros(n), np.zeros(n))["W"])
            for precision in precisions:
                message = rbf_layout.problem(values, nodes, precision)
                if message is not None:
                    raise StudyFileError(*_layout_source(study, law, choice), message)


def _layout_source(study: Study, law: str, choice) -> tuple[str, str]:
    """(file, field) of the last place that set one of law's RBF layout fields: --set, the
    study's controllers, the gain set's gains file; else the study itself (a named gain set)."""
    set_by = lambda overrides: next((name for name in rbf_layout.FIELDS if name in overrides), None)  # noqa: E731
    if (name := set_by(study.overrides.get(law, {}))) is not None:
        return "--set", f"{law}.{name}"
    if (name := set_by((study.controllers or {}).get(law, {}))) is not None:
        return study.source, f"controllers.{law}.{name}"
    if isinstance(choice, tuple):                       # a gains file, as _params reads it
        _, path, overrides = choice
        if (name := set_by(overrides.get(law, {}))) is not None:
            return str(path), f"{law}.{name}"
    return study.source, f"controllers.{law}"


def apply_overrides(params: dict, overrides: dict, law: str, error, fixed=("dt",),
                    domains: dict | None = None) -> dict:
    """params with each field replaced; a scalar applies to every element of the field.
    fixed: fields a study may not set this way (an arm law's dt is the study's period).
    domains: DOMAINS[law] of the control module (field -> Domain.as_dict()): a value outside
    its field's domain is an error."""
    out = dict(params)
    for name, value in overrides.items():
        where = f"{law}.{name}"
        if name not in params:
            close = difflib.get_close_matches(name, list(params), n=1, cutoff=0.5)
            raise error(where, f"unknown gain{f' (did you mean {close[0]!r}?)' if close else ''}; "
                        f"{law} has {', '.join(params)}")
        if name in fixed:
            raise error(where, "dt is the study's control period (set `dt:` in the study)")
        shape = np.shape(params[name])
        given = np.asarray(value, dtype=float)
        if given.ndim == 0:
            out[name] = np.full(shape, float(given)) if shape else float(given)
        elif given.size == int(np.prod(shape)) and shape:
            out[name] = given.reshape(shape)
        else:
            raise error(where, f"expected one number or {int(np.prod(shape)) if shape else 1}, got {given.size}")
        if not np.all(np.isfinite(out[name])):
            raise error(where, "expected finite numbers")
        if name in (domains or {}):
            domain = Domain.from_dict(domains[name])
            bad = domain.first_outside(np.ravel(out[name]))
            if bad is not None:
                raise error(where, f"{bad:g} is outside the gain's domain: expected {domain.describe()}")
    return out


def _scenario(study: Study, robot: RobotFiles, n: int, variant: Variant | None, fail) -> Scenario:
    plant = {**_plant_dict(study), **(variant.plant if variant else {})}
    prefix = f"variants[{study.variants.index(variant)}]." if variant else ""
    limit = plant.get("torque_limit_scale")
    limit_scale = _per_joint(limit, n, f"{prefix}plant.torque_limit_scale", fail) if limit is not None else (1.0,) * n
    q0, dq0, reference = references.initial_and_reference(study, robot, n, fail)
    plant_robot = robot_files(study, plant["robot"], f"{prefix}plant.robot") if plant.get("robot") else None
    dist = disturbances(study, variant.disturbances if variant else None)
    for name in ("wind_constant", "wind_amplitude"):
        values = getattr(dist, name)
        if values and len(values) not in (1, n):
            fail(f"{prefix}disturbances.wind", f"expected {n} numbers (one per joint) or one, got {len(values)}")
    return Scenario(variant.key if variant else study.name, variant.title if variant else (study.title or study.name),
                    study.duration, reference, q0=q0, dq0=dq0, disturbances=dist,
                    mass_scale=plant.get("mass_scale", 1.0), inertia_scale=plant.get("inertia_scale"),
                    limit_scale=limit_scale, robot=robot, plant=plant_robot,
                    embedded=_embedded(study, robot, variant, prefix, fail))


def _plant_dict(study: Study) -> dict:
    p = study.plant
    return {k: v for k, v in (("robot", p.robot), ("mass_scale", p.mass_scale), ("inertia_scale", p.inertia_scale),
                              ("torque_limit_scale", p.torque_limit_scale)) if v is not None}


def _per_joint(value, n: int, where: str, fail) -> tuple:
    if isinstance(value, list):
        if len(value) != n:
            fail(where, f"expected {n} numbers (one per joint), got {len(value)}")
        return tuple(float(x) for x in value)
    return (float(value),) * n


AERIAL, FIXED_BASE = "aerial", "fixed-base"


def _aerial_scenarios(study: Study, robot: RobotFiles, scenario: Scenario, fail) -> tuple:
    """The study's scenario on the flying platform, then (unless `fixed_base: false`) the same
    scenario on a fixed base: identical references, noise and gains, so the difference is the
    platform's alone."""
    if platform_data(robot.robot_file) is None:
        fail("platform", f"the robot {robot.name} has no platform: its robot file needs a `platform:` section "
                         "(docs/aerial.md)")
    for path in (robot.aerial_model(".py"), robot.flight_control(".py")):
        if not path.exists():
            fail("platform", f"{path} does not exist: run `derive` on {robot.robot_file} (it writes the aerial "
                             "model and the flight controller)")
    _check_flight_gains(study, robot, fail)
    if study.variants or study.plant.robot or study.plant.mass_scale != 1.0 or study.plant.inertia_scale:
        fail("platform", "a study with a platform simulates the robot's own aerial model: variants and plant "
                         "changes are not supported with it")
    aerial = replace(scenario, key=AERIAL, title=f"{scenario.title} (on the flying platform)", platform=study.platform)
    if not study.platform.fixed_base:
        return (aerial,)
    return aerial, replace(scenario, key=FIXED_BASE, title=f"{scenario.title} (fixed base)")


def _check_flight_gains(study: Study, robot: RobotFiles, fail) -> None:
    """The study's flight_gains on the flight controller's defaults (names, sizes), and its
    period a whole multiple of the study's."""
    from .models import python_flight_control
    module = python_flight_control(robot)
    params = apply_overrides(module.flight_init(), study.platform.flight_gains, "platform.flight_gains",
                             lambda where, message: StudyFileError(study.source, where, message), fixed=(),
                             domains=getattr(module, "FLIGHT_DOMAINS", {}))
    flight_dt = float(params.get("dt", study.dt))
    ratio = flight_dt / study.dt
    if not (ratio >= 1 - 1e-9 and abs(ratio - round(ratio)) <= 1e-9 * ratio):
        fail("platform.flight_gains.dt" if "dt" in study.platform.flight_gains else "dt",
             f"the flight controller's period ({flight_dt:g} s) must be a whole multiple of the study's dt "
             f"({study.dt:g} s)")
