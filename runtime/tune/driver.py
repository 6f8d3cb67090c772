"""CMA-ES (pycma) over one law's search space in unit coordinates, with a fixed budget of
evaluations, a checkpoint after every generation and an exact resume: the checkpoint holds the
optimiser, numpy's global random state (pycma draws from it) and the history so far."""
from __future__ import annotations

import math
import os
import pickle
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

SIGMA0 = 0.2            # initial step size in unit coordinates (a fifth of every range)


@dataclass
class Search:
    """One CMA-ES run and everything it evaluated."""
    law: str
    weight: float                   # the chattering weight of its cost
    budget: int
    seed: int
    fingerprint: str = ""           # the problem (study, seeds, space, cost): a checkpoint of another is ignored
    evaluations: int = 0
    best_unit: list = field(default_factory=list)
    best_cost: float = math.inf
    best_summary: dict = field(default_factory=dict)
    curve: list = field(default_factory=list)       # [evaluations, best cost so far] per generation
    points: list = field(default_factory=list)      # [tracking, chattering, cost] per evaluation
    done: bool = False


def run_search(search: Search, x0, evaluate_batch, score, checkpoint: Path | None = None,
               progress=None, sigma0: float = SIGMA0, incumbent: dict | None = None) -> Search:
    """evaluate_batch(list of unit vectors) -> list of results; score(result) -> summary dict
    with "cost", "tracking", "chattering".  incumbent: x0's summary, evaluated already (not
    counted in the budget): the best so far at the start, so the result is never worse than x0.
    Resumes from `checkpoint` when it holds this search."""
    import cma

    state = _load(checkpoint, search)
    if state is not None and state["search"].done:
        return state["search"]
    if state is None:
        es = cma.CMAEvolutionStrategy(list(np.clip(x0, 0.0, 1.0)), sigma0,
                                      {"bounds": [0.0, 1.0], "seed": search.seed, "verbose": -9,
                                       "maxfevals": search.budget, "CMA_stds": None})
        if incumbent is not None and math.isfinite(incumbent["cost"]):
            search.best_cost, search.best_unit, search.best_summary = (
                incumbent["cost"], [float(v) for v in np.clip(x0, 0.0, 1.0)], incumbent)
    else:
        search, es = state["search"], state["es"]
        np.random.set_state(state["numpy_random"])
    while search.evaluations < search.budget:
        remaining = search.budget - search.evaluations
        solutions = es.ask()
        batch = [np.clip(np.asarray(x, dtype=float), 0.0, 1.0) for x in solutions[:remaining]]
        summaries = [score(r) for r in evaluate_batch(batch)]
        costs = [s["cost"] if math.isfinite(s["cost"]) else math.inf for s in summaries]
        for x, s in zip(batch, summaries):
            search.points.append([s["tracking"], s["chattering"], s["cost"]])
            if s["cost"] < search.best_cost:
                search.best_cost, search.best_unit, search.best_summary = s["cost"], [float(v) for v in x], s
        search.evaluations += len(batch)
        search.curve.append([search.evaluations, search.best_cost])
        if len(batch) == len(solutions):       # a last, partial generation is only recorded
            es.tell(solutions, [c if math.isfinite(c) else 1e300 for c in costs])
        search.done = search.evaluations >= search.budget
        _save(checkpoint, search, es)
        if progress:
            progress(search)
    return search


def _load(path: Path | None, search: Search):
    if path is None or not path.is_file():
        return None
    with open(path, "rb") as handle:
        state = pickle.load(handle)
    saved = state["search"]
    same = ((saved.law, saved.weight, saved.budget, saved.seed, saved.fingerprint)
            == (search.law, search.weight, search.budget, search.seed, search.fingerprint))
    return state if same else None


def _save(path: Path | None, search: Search, es) -> None:
    if path is None:
        return
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_suffix(".tmp")
    with open(temporary, "wb") as handle:
        pickle.dump({"search": search, "es": es, "numpy_random": np.random.get_state()}, handle)
    os.replace(temporary, path)
