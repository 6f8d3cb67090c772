"""The `simulate` command:

    simulate case-a|case-b|robustness [--controller NAME|all] [--backend python|c]
             [--dt SECONDS] [--seed N] [--gains paper|matched|both] [--out DIR]

writes DIR/metrics.json, DIR/timeseries_<controller>.csv, PNG figures and DIR/report.md
(with --gains both, the second set's files go to DIR/matched/ and DIR/report.md has both).
"""
from __future__ import annotations

import argparse
import difflib
import math
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from . import closed_loop_c, figures, gains, scenarios, trajectories
from .models import embedded, laws, robot_data
from .outputs import csv_stride, settings_block, write_metrics, write_timeseries
from .report import case_report, robustness_report
from .simulate import Settings, simulate

DEFAULT_GAINS = {"case-a": "both", "case-b": "both", "robustness": "paper"}


def gain_sets(choice: str | None, study: str) -> list[str]:
    choice = choice or DEFAULT_GAINS[study]
    return list(gains.GAIN_SETS) if choice == "both" else [choice]


def positive(kind):
    """An argparse type: a finite number > 0 (NaN, inf, 0 and negatives are refused)."""
    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a {kind.__name__}, got {text!r}") from None
        if not (math.isfinite(value) and value > 0):
            raise argparse.ArgumentTypeError(f"expected a finite value > 0, got {text!r}")
        return value
    return parse


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="simulate", description="Closed-loop simulation of the paper's "
                                "Case A and Case B (and a robustness study) with metrics, figures and a report.")
    p.add_argument("--version", action="version", version=f"simulate {sys.modules[__package__].__version__}")
    p.add_argument("study", choices=["case-a", "case-b", "robustness"])
    p.add_argument("--controller", default="all",
                   help="a comma-separated list of the controllers generated for the robot (its "
                        "control module's LAWS), or all (default)")
    p.add_argument("--backend", choices=["c", "python"], default=None,
                   help="c: the whole loop in generated C (default when a C compiler is found); "
                        "python: the generated Python")
    p.add_argument("--dt", type=positive(float), default=1e-4, help="control period [s] (default 1e-4)")
    p.add_argument("--substeps", type=positive(int), default=None,
                   help="RK4 steps per control period (default: steps of at most 1e-4 s)")
    p.add_argument("--seed", type=int, default=0, help="seed of the noise sequences (default 0)")
    p.add_argument("--duration", type=positive(float), default=None,
                   help="simulated time [s] (default: 15 for case-a and robustness, 5 for case-b)")
    p.add_argument("--csv-every", type=positive(float), default=1e-3, help="time between CSV rows [s] (default 1e-3)")
    p.add_argument("--samples", type=positive(int), default=10_000, help="Monte Carlo workspace samples (case-b)")
    p.add_argument("--gains", choices=[*gains.GAIN_SETS, "both"], default=None,
                   help="nominal input gains: paper (b0 = 60, DeltaM = 1/60), matched (b0_i = "
                        "sqrt(g_min g_max) of diag(M^-1) over the joint limits), or both, paper first "
                        f"(default: {DEFAULT_GAINS['case-a']} for case-a and case-b, "
                        f"{DEFAULT_GAINS['robustness']} for robustness)")
    p.add_argument("--out", type=Path, default=None, help="output folder (default out/<study>)")
    return p


def _say(*parts):
    print(*parts, file=sys.stderr, flush=True)


def _progress(label: str):
    def report(fraction: float):
        print(f"\r  {label}: {100 * fraction:5.1f} %", end="", file=sys.stderr, flush=True)
    return report


def _laws(choice: str, robot=None) -> list[str]:
    """The controllers asked for; an unknown name is a ValueError with the closest known one."""
    known = list(laws(robot or embedded("paper_arm")))
    if choice == "all":
        return known
    chosen = [law.strip() for law in choice.split(",") if law.strip()]
    for law in chosen:
        if law not in known:
            close = difflib.get_close_matches(law, known, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ValueError(f"--controller: unknown controller {law!r}{hint}; the generated ones are "
                             f"{', '.join(known)}")
    return chosen


def run_all(scenario, laws, settings) -> list:
    runs = []
    for law in laws:
        started = time.perf_counter()
        progress = _progress(f"{scenario.key} {law}") if settings.backend == "python" else None
        run = simulate(scenario, law, settings, progress)
        if progress:
            print(file=sys.stderr)
        m = run.metrics
        flags = [k for k in ("nan_torque", "nan_state", "blew_up", "lost_tracking") if m[k]]
        _say(f"  {scenario.key:>16} {law:<16} RMSE(t>=1 s) = "
             + " / ".join(f"{j['rmse_after_1s']:.3g}" if j["rmse_after_1s"] is not None else "-" for j in m["joints"])
             + f" rad  [{time.perf_counter() - started:.2f} s]" + (f"  {', '.join(flags)}" if flags else ""))
        runs.append(run)
    return runs


def case_b_kinematics(out: Path, samples: int, seed: int) -> tuple[list[Path], dict]:
    """Figures 11 and 12 and the numbers of the IK end point, on the Table 1 arm."""
    arm = embedded("paper_arm_table1")
    start, goal = scenarios.case_b_end_points()
    start_tip = trajectories.tip_position(arm, start)
    goal_tip = trajectories.tip_position(arm, goal)
    _, tips = trajectories.sample_workspace(arm, samples, seed)
    t = np.linspace(0.0, scenarios.CASE_B_DURATION, 501)
    planned = scenarios.case_b().reference(t)
    paths = [figures.workspace(tips, start_tip[:2], scenarios.CASE_B_TARGET, out / "workspace.png",
                               f"{samples} uniform samples in [q_min, q_max]"),
             figures.planned_trajectory(planned, out / "planned_trajectory.png")]
    info = {"kinematics_robot": arm.name, "start_q_deg": np.degrees(start).tolist(),
            "start_tip_m": start_tip.tolist(), "target_xy_m": list(scenarios.CASE_B_TARGET),
            "goal_q_deg_elbow_up": np.degrees(goal).tolist(), "goal_tip_m": goal_tip.tolist(),
            "goal_tip_error_m": float(np.hypot(*(goal_tip[:2] - np.array(scenarios.CASE_B_TARGET)))),
            "goal_orientation_deg": float(np.degrees(goal.sum())), "paper_orientation_deg": 115.0,
            "workspace_samples": samples, "workspace_sampling": "uniform in [q_min, q_max] (eq. (41) read as a range)"}
    return paths, info


def simulate_case(study: str, args, settings: Settings, out: Path, kinematics: bool = True):
    """One gain set: runs, CSV, figures, metrics.json and report.md in `out`; returns
    (metrics, PNG paths, extra report text)."""
    duration = args.duration or (15.0 if study == "case-a" else scenarios.CASE_B_DURATION)
    scenario = scenarios.case_a(duration) if study == "case-a" else scenarios.case_b(duration)
    _say(f"simulate {study}: {scenario.title}, {duration:g} s, dt = {settings.dt:g} s, backend {settings.backend}, "
         f"{settings.gains} gains")
    runs = run_all(scenario, _laws(args.controller), settings)
    stride = csv_stride(settings.dt, args.csv_every)
    for run in runs:
        write_timeseries(run, out / f"timeseries_{run.law}.csv", stride)
    case_title = "Case A" if study == "case-a" else "Case B"
    paths = figures.case_figures(runs, out, case_title)
    extra, info = "", {}
    if study == "case-b" and kinematics:
        kinematic_paths, info = case_b_kinematics(out, args.samples, args.seed)
        shown = next((r for r in runs if r.law == "bfasmc_nn"), runs[0])
        lengths = robot_data(embedded("paper_arm_table1").robot_file).a
        frames = figures.arm_frames(lengths, shown.t, shown.q, scenarios.CASE_B_TARGET, out,
                                    f"{shown.label}: the Table 1 arm reaching the leaf")
        paths = kinematic_paths + paths + frames
        extra = ("## Case B kinematics (Table 1 arm)\n\n"
                 f"- start pose q = ({info['start_q_deg'][0]:.1f}, {info['start_q_deg'][1]:.1f}) deg, tip at "
                 f"({info['start_tip_m'][0]:.3f}, {info['start_tip_m'][1]:.3f}) m\n"
                 f"- elbow-up IK of the leaf ({info['target_xy_m'][0]}, {info['target_xy_m'][1]}) m: q = "
                 f"({info['goal_q_deg_elbow_up'][0]:.1f}, {info['goal_q_deg_elbow_up'][1]:.1f}) deg; forward "
                 f"kinematics puts the tip {info['goal_tip_error_m']:.1e} m from the target; q1 + q2 = "
                 f"{info['goal_orientation_deg']:.1f} deg (paper: 115 deg)\n"
                 f"- the dynamics are the Section 5 arm's; the joint trajectory is planned on Table 1\n"
                 f"- workspace: {info['workspace_samples']} samples, {info['workspace_sampling']}"
                 + (f"\n- Figure 19 (arm_frames.png, arm.gif) draws {shown.label}'s "
                    f"run with {settings.gains} gains" if shown else ""))
    metrics = {"study": study, "title": scenario.title,
               "settings": settings_block(runs, {"case_b": info} if info else None),
               "controllers": {run.law: run.metrics for run in runs}}
    write_metrics(out / "metrics.json", metrics)
    pngs = [str(p) for p in paths if p.suffix == ".png"]
    (out / "report.md").write_text(case_report(study, f"{scenario.title}: results", metrics, pngs, extra))
    return metrics, pngs, extra


def run_case(study: str, args, settings: Settings, out: Path) -> dict:
    """The first gain set in `out`, any further one in `out/<set>/`; with more than one,
    out/report.md and out/metrics.json hold all of them (the first set's figures)."""
    first, *rest = gain_sets(args.gains, study)
    metrics, pngs, extra = simulate_case(study, args, replace(settings, gains=first), out)
    if not rest:
        return metrics
    others = []
    for gain_set in rest:
        folder = out / gain_set
        folder.mkdir(parents=True, exist_ok=True)
        other, other_pngs, _ = simulate_case(study, args, replace(settings, gains=gain_set), folder,
                                             kinematics=False)
        others.append((other, gain_set, other_pngs))
    metrics["other_gain_sets"] = {folder: {"folder": folder, "settings": m["settings"], "controllers": m["controllers"]}
                                  for m, folder, _ in others}
    write_metrics(out / "metrics.json", metrics)
    (out / "report.md").write_text(case_report(study, f"{metrics['title']}: results", metrics, pngs, extra, others))
    return metrics


def run_robustness(args, settings: Settings, out: Path) -> dict:
    duration = args.duration or 15.0
    results, reports = {}, []
    for gain_set in gain_sets(args.gains, "robustness"):
        table = {}
        _say(f"simulate robustness: Case A variants, {duration:g} s each, backend {settings.backend}, {gain_set} gains")
        nominal_settings = None
        for scenario in scenarios.robustness(duration, dropout_start=min(5.0, duration / 2)):
            runs = run_all(scenario, _laws(args.controller), replace(settings, gains=gain_set))
            table[scenario.key] = {"title": scenario.title, "controllers": {r.law: r.metrics for r in runs},
                                   "settings": settings_block(runs)}
            nominal_settings = nominal_settings or table[scenario.key]["settings"]
        suffix = "" if not results else f"_{gain_set}"
        figure = figures.robustness_bars(table, out / f"robustness{suffix}.png")
        reports.append(robustness_report(table, nominal_settings, None if not results else gain_set)
                       + f"\n![robustness]({figure.name})\n")
        results[gain_set] = table
    first = next(iter(results))
    content = {"study": "robustness", "gains": first, "scenarios": results[first]}
    if len(results) > 1:
        content["other_gain_sets"] = {k: {"scenarios": v} for k, v in results.items() if k != first}
    write_metrics(out / "metrics.json", content)
    (out / "report.md").write_text("\n".join(reports))
    return results[first]


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    backend = args.backend or ("c" if closed_loop_c.available() else "python")
    if backend == "c" and not closed_loop_c.available():
        _say("simulate: error: no C compiler (gcc or $CC) for --backend c")
        return 2
    settings = Settings(dt=args.dt, substeps=args.substeps, seed=args.seed, backend=backend)
    missing = [p for p in (embedded(n).model(".py") for n in ("paper_arm", "paper_arm_table1"))
               if not p.exists()]
    if missing:
        _say(f"simulate: error: {missing[0]} does not exist: run `derive` in this folder first "
             "(or set TALON_GENERATED to a generated/ folder)")
        return 2
    try:                       # before anything runs or is written
        _laws(args.controller)
    except ValueError as error:
        _say(f"simulate: error: {error}")
        return 2
    out = args.out or Path("out") / args.study
    out.mkdir(parents=True, exist_ok=True)
    if args.study == "robustness":
        run_robustness(args, settings, out)
    else:
        run_case(args.study, args, settings, out)
    _say(f"wrote {out}/report.md, metrics.json" + ("" if args.study == "robustness" else ", CSV") + " and figures")
    return 0


if __name__ == "__main__":
    sys.exit(main())
