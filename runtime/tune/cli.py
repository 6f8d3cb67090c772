"""The `tune` command:

    tune STUDY [--controllers NAME,NAME] [--budget N] [--workers W] [--seed S] [--out DIR]
         [--scheduler ADDRESS] [--duration SECONDS] [--train-seeds N,N] [--no-sweep]

For each controller, CMA-ES over its tunable gains (TUNABLE of the generated control module),
the whole closed loop in C as the evaluation, the same cost and budget for every law; then the
held-out evaluation.  Writes DIR/tuned.yaml, DIR/tune.json, DIR/convergence.png,
DIR/pareto.png, DIR/report.md; DIR/checkpoint/ lets an interrupted tune resume (run the same
command again).  Bad input: one line `tune: error: FILE: FIELD: ...`, exit 2, nothing written.
"""
from __future__ import annotations

import argparse
import difflib
import sys
import time
from pathlib import Path

from ... import __version__
from .. import closed_loop_c, studies
from ..models import laws as robot_laws
from ..study import StudyFileError, load
from .cost import FAILURE_COST, CostWeights
from .evaluate import plan_of
from .executor import ExecutorError, executor
from .outputs import write_all
from .problem import HELDOUT_SEEDS, TRAIN_SEEDS, problem
from .progress import Bar
from .tuner import tune_law

DEFAULT_BUDGET = 300


def _count(minimum: int):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"expected an integer >= {minimum}, got {value}")
        return value
    return parse


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not (value > 1.0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"expected a duration > 1 s (the cost starts at 1 s), got {text!r}")
    return value


def _seeds(text: str) -> tuple:
    try:
        seeds = tuple(int(s) for s in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seeds N,N,..., got {text!r}") from None
    if len(set(seeds)) != len(seeds) or any(s < 0 for s in seeds):
        raise argparse.ArgumentTypeError(f"expected distinct seeds >= 0, got {text!r}")
    return seeds


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="tune", description=__doc__.split("\n\n")[1].strip(),
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("study", help="a study file or a shipped study (case-a, case-b)")
    p.add_argument("--controllers", help="comma list of controllers (default: every one the robot has)")
    p.add_argument("--budget", type=_count(2), default=DEFAULT_BUDGET,
                   help=f"CMA-ES evaluations per controller (default {DEFAULT_BUDGET})")
    p.add_argument("--workers", type=_count(1), default=2, help="local worker processes (default 2)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="a Dask distributed scheduler instead of the pool")
    p.add_argument("--seed", type=_count(0), default=0, help="seed of the optimiser (default 0)")
    p.add_argument("--out", type=Path, help="output folder (default out/tune-<study>)")
    p.add_argument("--duration", type=_seconds, help="duration of the training runs (default: the study's)")
    p.add_argument("--train-seeds", type=_seeds, default=TRAIN_SEEDS,
                   help=f"noise seeds of the training runs (default {','.join(map(str, TRAIN_SEEDS))})")
    p.add_argument("--chattering-weight", type=float, default=CostWeights.chattering,
                   help=f"w of the cost (default {CostWeights.chattering:g})")
    p.add_argument("--no-sweep", action="store_true", help="skip the chattering-weight sweep (no Pareto runs)")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress bar")
    p.add_argument("--version", action="version", version=f"tune {__version__}")
    return p


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    try:
        return _run(args)
    except StudyFileError as exc:
        print(f"tune: error: {exc}", file=sys.stderr)
        return 2
    except ExecutorError as exc:
        print(f"tune: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\ntune: interrupted; the same command resumes from the checkpoint", file=sys.stderr)
        return 130


def _controllers(args, study) -> list:
    plan = plan_of(study)
    known = list(robot_laws(plan.robot))
    if not args.controllers:
        return list(study.controllers or known)
    names = [n.strip() for n in args.controllers.split(",") if n.strip()]
    for name in names:
        if name not in known:
            close = difflib.get_close_matches(name, known, n=1)
            raise StudyFileError("--controllers", name, f"unknown controller{f' (did you mean {close[0]!r}?)' if close else ''}; "
                                 f"{plan.robot.name} has {', '.join(known)}")
    return names


def _run(args) -> int:
    import cma
    path = studies.find(args.study)
    if path is None:
        raise StudyFileError(args.study, "", f"no such study file, nor a shipped study ({', '.join(studies.shipped())})")
    if not (args.chattering_weight >= 0 and args.chattering_weight < float("inf")):
        raise StudyFileError("--chattering-weight", "", f"expected a finite number >= 0, got {args.chattering_weight}")
    if args.scheduler is None and closed_loop_c.compiler() is None:
        raise StudyFileError("--backend", "", "tune evaluates the closed loop in C: no C compiler found (set $CC)")
    study = load(path)
    names = _controllers(args, study)
    problems = [problem(study, law, args.train_seeds, args.duration) for law in names]   # every check first
    out = args.out or Path("out") / f"tune-{study.name}"
    weights = CostWeights(chattering=args.chattering_weight)
    pool = executor(args.workers, args.scheduler)
    start = time.perf_counter()
    labels = robot_laws(plan_of(problems[0].train).robot)
    results = []
    try:
        for index, prob in enumerate(problems):
            paper = _paper_params(prob)
            bar = Bar(labels.get(prob.law, {}).get("label", prob.law), enabled=not args.quiet)
            results.append(tune_law(prob, args.budget, args.seed, pool, weights, out, bar.update, index,
                                    sweep=not args.no_sweep, paper_params=paper))
            bar.close(results[-1].main)
    finally:
        pool.close()
    header = {"study": study.name, "study_file": str(path), "budget": args.budget, "seed": args.seed,
              "train_seeds": list(args.train_seeds), "heldout_seeds": list(HELDOUT_SEEDS),
              "duration": args.duration or study.duration, "executor": pool.name,
              "cma_version": cma.__version__, "wall_seconds": time.perf_counter() - start,
              "cost": {"chattering_weight": weights.chattering, "saturation_weight": weights.saturation,
                       "failure_cost": FAILURE_COST, "definition": COST_TEXT}}
    write_all(out, header, results, labels)
    print(f"tune: wrote {out}/tuned.yaml, tune.json, convergence.png, pareto.png, report.md")
    return 0


COST_TEXT = ("mean over the seeds of [max over joints of the RMSE after 1 s (rad) + w x mean over joints of the "
             "torque variation per second / the joint's torque limit + w_sat x max over joints of the fraction "
             "of samples at the torque limit], a failed run (NaN torque or state, blow-up, lost tracking) "
             "costing FAILURE_COST instead.")


def _paper_params(prob):
    """Table 2's gains for the same law (the robot's `paper` set), when the robot has it."""
    from ..study import with_changes
    try:
        plan = plan_of(with_changes(prob.train, gains=("paper",)))
    except StudyFileError:
        return None
    return plan.params["paper"][prob.law]
