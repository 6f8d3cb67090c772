"""The tune of one law: its defaults' cost, the CMA-ES search at the main chattering weight,
the sweep of the weight for the Pareto front, and the held-out evaluation."""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from .cost import CostWeights, summary
from .driver import SIGMA0, Search, run_search
from .evaluate import Task, evaluate, plan_of
from .problem import Problem

SWEEP_FACTORS = (0.0, 0.1, 10.0)    # the Pareto sweep: these times the main chattering weight
SWEEP_SHARE = 4                     # each sweep run gets budget // SWEEP_SHARE evaluations
SWEEP_SIGMA0 = 0.1                  # started from the main optimum, a smaller step


@dataclass
class LawResult:
    law: str
    problem: Problem
    main: Search
    sweeps: list = field(default_factory=list)
    default: dict = field(default_factory=dict)       # training summary of the defaults
    heldout: dict = field(default_factory=dict)       # {"default": {...}, "tuned": {...}} per scenario and mean
    paper: dict = field(default_factory=dict)         # the paper set, if the robot has it

    @property
    def tuned_gains(self) -> dict:
        return self.problem.space.gains(self.main.best_unit)

    @property
    def tuned_params(self) -> dict:
        return self.problem.space.decode(self.main.best_unit)


def tune_law(problem: Problem, budget: int, seed: int, pool, weights: CostWeights, folder: Path | None,
             progress=None, law_index: int = 0, sweep: bool = True, paper_params: dict | None = None) -> LawResult:
    space = problem.space

    def batch(units):
        return pool.map(evaluate, [Task(problem.train, problem.law, space.decode(u), problem.seeds) for u in units])

    def searcher(weight, share_budget, index, x0, sigma0, incumbent=None):
        w = CostWeights(weight, weights.saturation)
        search = Search(problem.law, weight, share_budget, _search_seed(seed, law_index, index),
                        problem.fingerprint(w))
        checkpoint = folder / "checkpoint" / f"{problem.law}-{index}.pkl" if folder else None
        return run_search(search, x0, batch, lambda runs: summary(runs, w), checkpoint, progress, sigma0, incumbent)

    x0 = space.encode(space.defaults)
    default_runs = pool.map(evaluate, [Task(problem.train, problem.law, space.defaults, problem.seeds)])[0]
    default = summary(default_runs, weights)
    main = searcher(weights.chattering, budget, 0, x0, SIGMA0, incumbent=default)   # never worse than the defaults
    result = LawResult(problem.law, problem, main, default=default)
    if sweep:
        for i, factor in enumerate(SWEEP_FACTORS, start=1):
            result.sweeps.append(searcher(weights.chattering * factor, max(2, budget // SWEEP_SHARE), i,
                                          np.asarray(main.best_unit), SWEEP_SIGMA0))
    result.heldout = heldout(problem, pool, weights, {"default": space.defaults, "tuned": result.tuned_params,
                                                     **({"paper": paper_params} if paper_params else {})})
    if paper_params:
        result.paper = summary(evaluate(Task(problem.train, problem.law, paper_params, problem.seeds)), weights)
    return result


def _search_seed(seed: int, law_index: int, index: int) -> int:
    """pycma's seed of one search (never 0, which pycma reads as 'random')."""
    return 1 + seed * 10_007 + law_index * 101 + index


def heldout(problem: Problem, pool, weights: CostWeights, candidates: dict) -> dict:
    """candidate -> {"cost": mean over every held-out run, "scenarios": {key: summary}}."""
    tasks, index = [], []
    for name, params in candidates.items():
        for h in problem.heldout:
            tasks.append(Task(h.study, problem.law, params, h.study.seeds))
            index.append((name, h))
    out = {name: {"runs": [], "scenarios": {}} for name in candidates}
    for (name, h), runs in zip(index, pool.map(evaluate, tasks)):
        plan = plan_of(h.study)
        per = len(h.study.seeds)
        for k, scenario in enumerate(plan.scenarios):
            chunk = runs[k * per:(k + 1) * per]
            key = scenario.key if h.key == "case" else h.key
            out[name]["scenarios"][key] = summary(chunk, weights)
            out[name]["runs"] += chunk
    return {name: {"cost": summary(v["runs"], weights)["cost"], "scenarios": v["scenarios"]}
            for name, v in out.items()}


def finite(x) -> float | None:
    return float(x) if x is not None and math.isfinite(x) else None


def as_dict(search: Search) -> dict:
    return asdict(search)
