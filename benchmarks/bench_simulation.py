"""Wall time of Case A (15 s simulated, 1 kHz control, RK4) per controller, for the C and the
Python backend, each beside its anchor timed in the same run: the same loop written by hand
(benchmarks/anchors/loop.c and loop.py: the same plant, the same law, the same inputs;
tests/test_anchors.py checks that they compute the same trajectory).  Run from the
repository root:

    python benchmarks/bench_simulation.py [--controllers a,b] [--solve-ivp] [--repeat N]

Each law is divided by its own anchor (one hand-written anchor per law: a PD step costs a
fraction of BFASMC-NN's, so one anchor law would flatter or penalise the others).  Two RK4
settings: one RK4 step per control period (h = 1 ms) and the runtime's default (steps of at
most 0.1 ms: 10 per period).  Times are for the loop only (inputs drawn, libraries compiled
and loaded beforehand); a backend and its anchor are timed alternately, `--repeat` times
each (--python-repeat for the Python loops), and the best of each is shown: on a shared
machine the best is the least disturbed.  Two ratios: in wall time, and in the loop thread's
CPU time (time.thread_time), which leaves out the time the thread waits for a core on a loaded
machine (benchmarks/sim_instructions.py counts the C loops' instructions, which no load
changes).  --solve-ivp adds the Python loop calling scipy's solve_ivp once per period (RK45,
its default tolerances), a baseline of about a minute.

Python's cyclic garbage collector is off during each timed run (as timeit does), after a
gc.collect(): a full collection is a pass over every object of the process (about 15 ms
here) and falls in whichever loop's kept tuples cross its threshold, so with it on, the same
loop's time moves by 10-20 % with what ran before it.  --gc leaves it on, as in a user's run
(the plain-Python anchor keeps a tuple per period and pays for those passes; the backend's
loop keeps flat lists of floats, which the collector does not track).
"""
from __future__ import annotations

import argparse
import gc
import os
import sys
from dataclasses import replace
from pathlib import Path

from talon_robotics.runtime import models, studies
from talon_robotics.runtime.plan import resolve
from talon_robotics.runtime.simulate import Settings, execute, prepare
from talon_robotics.runtime.study import load, with_changes

sys.path.insert(0, str(Path(__file__).resolve().parent / "anchors"))
import loop as python_anchor  # noqa: E402
import native as c_anchor  # noqa: E402

DT = 1e-3
DURATION = 15.0
GAINS = "paper"        # Table 2, as the figures; the time per step is what is measured


def best_of(repeat: int, *runs, collector: bool = False) -> list[tuple[float, float, int]]:
    """Each run() -> (wall seconds, CPU seconds, periods done), called alternately `repeat`
    times, each from a collected heap and, unless `collector`, with the cyclic garbage
    collector off: per run the best wall time, the best CPU time and the periods done."""
    results = [(float("inf"), float("inf"), 0)] * len(runs)
    for _ in range(repeat):
        results = [(min(wall, new[0]), min(cpu, new[1]), new[2])
                   for (wall, cpu, _), new in zip(results, [timed(run, collector) for run in runs])]
    return results


def timed(run, collector: bool):
    gc.collect()
    if not collector:
        gc.disable()
    try:
        return run()
    finally:
        gc.enable()


def backend_run(scenario, law, settings):
    inputs, plant = prepare(scenario, law, settings)
    if settings.backend == "c":
        execute(inputs, scenario, law, plant, settings)      # compile and load outside the timing

    def run():
        out = execute(inputs, scenario, law, plant, settings)
        return out.seconds, out.cpu_seconds, out.steps_done
    return inputs, run


def anchor_run(anchor, law, inputs):
    def run():
        _, _, _, done, seconds, cpu_seconds = anchor.run(law, inputs)
        return seconds, cpu_seconds, done
    return run


def row(law, label, substeps, steps, backend, anchor=None) -> str:
    (wall, cpu, _), rk4 = backend, steps * substeps
    cells = f"{law:<16} {label:<9} {substeps:>5} {wall:10.4f} {1e6 * wall / rk4:9.3f}"
    if anchor is not None:
        cells += f" {anchor[0]:10.4f} {wall / anchor[0]:7.2f} {cpu / anchor[1]:7.2f}"
    notes = [f"{name} blew up at k = {k}" for name, (*_, k) in (("backend", backend), ("anchor", anchor or (0, 0, steps)))
             if k != steps]
    return cells + ("  " + "; ".join(notes) if notes else "")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--controllers", default=",".join(models.laws(models.embedded("paper_arm"))))
    p.add_argument("--solve-ivp", action="store_true", help="add the solve_ivp-per-period baseline")
    p.add_argument("--repeat", type=int, default=7, help="C runs per loop and setting (the best is shown)")
    p.add_argument("--python-repeat", type=int, default=3, help="Python runs per loop and setting")
    p.add_argument("--gc", action="store_true", help="leave the garbage collector on during the timed runs")
    args = p.parse_args(argv)
    study = with_changes(load(studies.find("case-a")), duration=DURATION, dt=DT)
    scenario = resolve(study).scenarios[0]
    steps = int(round(DURATION / DT))
    print(f"Case A, {DURATION:g} s at {1 / DT:g} Hz control = {steps} periods, {GAINS} gains; loop times in "
          "seconds, best of the runs.\nratio = backend / its anchor (the same law and plant written by hand, "
          "timed alternately with it in this run), in wall time;\ncpu = the same ratio in the loop thread's CPU "
          "time (time.thread_time: the time the thread was descheduled is not counted).")
    print("garbage collector " + ("on during the timed runs (--gc), each run from a collected heap"
                                  if args.gc else "off during the timed runs (--gc leaves it on)"))
    print(f"load average before the run: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores "
          "(a loaded machine inflates every time)\n")
    header = (f"{'controller':<16} {'backend':<9} {'RK4/T':>5} {'time [s]':>10} {'us/RK4':>9} "
              f"{'anchor [s]':>10} {'ratio':>7} {'cpu':>7}")
    print(header)
    print("-" * len(header))
    for law in args.controllers.split(","):
        for substeps in (1, 10):
            settings = Settings(dt=DT, substeps=substeps, gains=GAINS)
            inputs, c_run = backend_run(scenario, law, settings)
            c_anchor.run(law, inputs)                            # compiled outside the timing
            c, c_hand = best_of(args.repeat, c_run, anchor_run(c_anchor, law, inputs), collector=args.gc)
            print(row(law, "c", substeps, steps, c, c_hand), flush=True)
            _, py_run = backend_run(scenario, law, replace(settings, backend="python"))
            py, py_hand = best_of(args.python_repeat, py_run, anchor_run(python_anchor, law, inputs),
                                  collector=args.gc)
            print(row(law, "python", substeps, steps, py, py_hand), flush=True)
        if args.solve_ivp:
            settings = Settings(dt=DT, substeps=1, backend="python", integrator="solve_ivp", gains=GAINS)
            _, run = backend_run(scenario, law, settings)
            print(row(law, "solve_ivp", 1, steps, run()) + "  (python, RK45 per period; no anchor)", flush=True)
    print(f"\nload average after the run: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
