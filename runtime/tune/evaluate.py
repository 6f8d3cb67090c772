"""One evaluation: a law with a parameter dict on a study's scenarios and seeds, the whole
closed loop in C.  Runs in a worker process (pool or Dask): everything it needs is in the
picklable Task; each process plans a study once and keeps it."""
from __future__ import annotations

import hashlib
import pickle
from dataclasses import dataclass

import numpy as np

from ..plan import Plan, resolve
from ..simulate import Settings, simulate
from ..study import Study
from .cost import Terms, terms


@dataclass(frozen=True)
class Task:
    study: Study               # the (changed) study whose scenarios run
    law: str
    params: dict               # the full parameter dict
    seeds: tuple

    def key(self) -> str:
        return study_key(self.study)


_PLANS: dict[str, Plan] = {}


def study_key(study: Study) -> str:
    return hashlib.sha256(pickle.dumps(study)).hexdigest()


def plan_of(study: Study) -> Plan:
    key = study_key(study)
    if key not in _PLANS:
        _PLANS[key] = resolve(study)
    return _PLANS[key]


def evaluate(task: Task) -> list:
    """Terms per (scenario, seed), in order; a run that raises is a failure, never a crash."""
    plan = plan_of(task.study)
    out = []
    for scenario in plan.scenarios:
        for seed in task.seeds:
            out.append(_one(plan, scenario, task.law, task.params, seed))
    return out


def _one(plan: Plan, scenario, law: str, params: dict, seed: int) -> Terms:
    settings = Settings(dt=plan.study.dt, substeps=plan.study.substeps, backend="c", seed=int(seed), gains="tuned")
    try:
        run = simulate(scenario, law, settings, params=dict(params))
    except (ArithmeticError, ValueError, FloatingPointError):
        return Terms(np.nan, np.nan, np.nan, True)
    return terms(run.metrics, params.get("tau_max", np.inf))
