"""Wall time of Case A (15 s simulated, 1 kHz control, RK4) per controller, for the C
backend, the Python backend and a reference loop calling scipy's solve_ivp once per control
period.  Run from the repository root:

    python benchmarks/bench_simulation.py [--controllers a,b] [--skip-solve-ivp] [--repeat N]

Two RK4 settings are timed: one RK4 step per control period (h = 1 ms, the setting of the
anchors below) and the runtime's default (steps of at most 0.1 ms: 10 per period).  Times are
for the loop only (inputs drawn, library compiled and loaded beforehand); the C time is the
best of --repeat runs, the Python time with one RK4 step per period the best of 3.

Anchors measured on this machine class for a 2-joint arm with a PD law (issue 5): a
hand-written C loop 3.4 ms (the floor: about 0.2 us per RK4 step), CasADi mapaccum generated C
4.4 ms, plain Python floats 0.13 s, numpy arrays 1.7 s, solve_ivp per period about 6 s.
"""
from __future__ import annotations

import argparse
import os
import sys
from dataclasses import replace

from talon_robotics.runtime import models, studies
from talon_robotics.runtime.plan import resolve
from talon_robotics.runtime.study import load, with_changes
from talon_robotics.runtime.simulate import Settings, execute, prepare

ANCHORS = {"hand-written C loop (floor)": 3.4e-3, "CasADi mapaccum C": 4.4e-3,
           "plain Python floats": 0.13, "numpy arrays": 1.7, "solve_ivp per period": 6.0}
DT = 1e-3
DURATION = 15.0


def timed(scenario, law, settings, repeat: int = 1) -> tuple[float, int]:
    """Best loop time of `repeat` runs, and the periods simulated (15000 unless it blew up)."""
    inputs, plant = prepare(scenario, law, settings)
    best, done = float("inf"), 0
    for _ in range(repeat):
        out = execute(inputs, scenario, law, plant, settings)
        best, done = min(best, out.seconds), out.steps_done
    return best, done


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--controllers", default=",".join(models.laws(models.embedded("paper_arm"))))
    p.add_argument("--skip-solve-ivp", action="store_true")
    p.add_argument("--repeat", type=int, default=5, help="C runs per setting (best is shown)")
    args = p.parse_args(argv)
    study = with_changes(load(studies.find("case-a")), duration=DURATION, dt=DT, gains=("paper",))
    scenario = resolve(study).scenarios[0]
    laws = args.controllers.split(",")
    steps = int(round(DURATION / DT))
    print(f"Case A, {DURATION:g} s at {1 / DT:g} Hz control = {steps} periods; times in seconds "
          "(loop only).  'blew up at k': the run stopped early, its time is not comparable.")
    print(f"load average before the run: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores "
          "(a loaded machine inflates every time)\n")
    header = f"{'controller':<16} {'backend':<24} {'RK4 steps':>10} {'time [s]':>10} {'us/RK4 step':>12}  note"
    print(header)
    print("-" * len(header))
    for law in laws:
        rows = []
        for substeps in (1, 10):
            base = Settings(dt=DT, substeps=substeps)
            rows.append(("c", base, args.repeat))
            rows.append(("python", replace(base, backend="python"), 3 if substeps == 1 else 1))
        if not args.skip_solve_ivp:
            rows.append(("python + solve_ivp", Settings(dt=DT, substeps=1, backend="python",
                                                        integrator="solve_ivp"), 1))
        for label, settings, repeat in rows:
            seconds, done = timed(scenario, law, settings, repeat)
            rk4_steps = done * settings.rk4_substeps
            per_step = f"{1e6 * seconds / rk4_steps:12.3f}" if settings.integrator == "rk4" else f"{'-':>12}"
            note = "" if done == steps else f"blew up at k = {done}"
            shown = label if settings.integrator != "rk4" else f"{label}, {settings.rk4_substeps}/period"
            print(f"{law:<16} {shown:<24} {rk4_steps if settings.integrator == 'rk4' else '-':>10} "
                  f"{seconds:10.4f} {per_step}  {note}", flush=True)
    print("\nAnchors (PD law, 1 RK4 step per period):")
    for name, seconds in ANCHORS.items():
        print(f"  {name:<30} {seconds:g} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
