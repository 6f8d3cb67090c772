"""The Python API of the runtime: the same work as `simulate`, from code.

    from talon_robotics.runtime import api
    study = api.load_study("case-a")                      # a shipped study, or a study file
    study = api.change(study, duration=3.0, gains=("robot",),
                       controllers={"computed_torque": {"wn": 40.0}})
    result = api.run(study, backend="python")             # every run, checked first
    api.metrics(result)["computed_torque"]["joints"][0]["rmse_after_1s"]
    run = result.run("computed_torque")                   # time series: run.t, run.q, run.qr, run.tau_applied
    api.write(result, "out/my-study")                     # metrics.json, CSV, figures, report.md

Errors in a study are :class:`StudyFileError` (one line naming the file and the field).
"""
from __future__ import annotations

from pathlib import Path

from . import runner, studies
from .plan import Plan, resolve
from .runner import StudyResult
from .study import Study, StudyFileError, load, parse, with_changes

__all__ = ["Study", "StudyResult", "StudyFileError", "load_study", "parse_study", "change", "plan", "run",
           "metrics", "write"]


def load_study(name_or_path) -> Study:
    """A shipped study by name (case-a, case-b, robustness) or a study file."""
    path = studies.find(str(name_or_path))
    if path is None:
        raise StudyFileError(name_or_path, "", f"no such study file, nor a shipped study ({', '.join(studies.shipped())})")
    return load(path)


def parse_study(data: dict, folder=".") -> Study:
    """A study from a mapping in the study-file format (paths relative to `folder`)."""
    return parse(data, "<python>", Path(folder).resolve())


def change(study: Study, **fields) -> Study:
    """A copy with fields replaced (the names of the study file: duration, dt, gains, seeds,
    controllers, reference, ...); the copy is checked again when it is planned or run."""
    return with_changes(study, **fields)


def plan(study: Study) -> Plan:
    """The study checked against its robot: controllers, gains, scenarios (nothing runs)."""
    return resolve(study)


def run(study: Study, backend: str | None = None, quiet: bool = True) -> StudyResult:
    return runner.run(resolve(study), backend, say=(lambda line: None) if quiet else None)


def metrics(result: StudyResult, gain_set: str | None = None, scenario: str | None = None) -> dict:
    """controller -> metrics (as in metrics.json) of one gain set and scenario (default: the first)."""
    gain_set = gain_set or result.plan.gain_sets[0]
    return result.metrics[gain_set][scenario or result.plan.scenarios[0].key]


def write(result: StudyResult, out) -> Path:
    """The files `simulate` writes; returns the report's path."""
    return runner.write(result, Path(out))
