"""Throughput of `tune`'s evaluation: evaluations per second of Case A (the study's own 15 s
and dt = 1e-4 s, the C closed loop, one training seed) per controller, in one process and
through the process pool.  One evaluation = one gain vector on every training seed, as the
tune counts it.  Run from the repository root:

    python benchmarks/bench_tune.py [--controllers a,b] [--evaluations N] [--workers W] [--duration S]

The C closed loop of each law is compiled (and cached) before the clock starts.  The gain
vectors are drawn uniformly in the law's search space (seed 0), as CMA-ES's first generations
spread, so failing gains (which end early) are counted as they come.
"""
from __future__ import annotations

import argparse
import time

import numpy as np
from talon_robotics.runtime import api
from talon_robotics.runtime.tune.evaluate import Task, evaluate
from talon_robotics.runtime.tune.executor import executor
from talon_robotics.runtime.tune.problem import problem


def rate(prob, evaluations: int, workers: int) -> float:
    rng = np.random.default_rng(0)
    tasks = [Task(prob.train, prob.law, prob.space.decode(rng.uniform(size=prob.space.size)), prob.seeds)
             for _ in range(evaluations)]
    pool = executor(workers)
    try:
        pool.map(evaluate, tasks[:max(1, workers)])         # warm: fork, load the compiled loop
        start = time.perf_counter()
        pool.map(evaluate, tasks)
        return evaluations / (time.perf_counter() - start)
    finally:
        pool.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--controllers", help="comma list (default: every controller of Case A)")
    parser.add_argument("--evaluations", type=int, default=20)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--duration", type=float, help="training-run duration (default: the study's 15 s)")
    args = parser.parse_args()
    study = api.load_study("case-a")
    names = args.controllers.split(",") if args.controllers else list(api.plan(study).laws)
    print(f"Case A, {args.duration or study.duration} s at dt = {study.dt} s, C backend, one training seed, "
          f"{args.evaluations} evaluations per controller")
    print(f"{'controller':>16} | {'1 process [eval/s]':>18} | {f'{args.workers} workers [eval/s]':>18}")
    for law in names:
        prob = problem(study, law, seeds=(1,), duration=args.duration)
        evaluate(Task(prob.train, law, prob.space.defaults, prob.seeds))      # compile outside the clock
        print(f"{law:>16} | {rate(prob, args.evaluations, 1):18.2f} | {rate(prob, args.evaluations, args.workers):18.2f}")


if __name__ == "__main__":
    main()
