"""The files of a tune: tuned.yaml (a gains file), tune.json, convergence.png, pareto.png and
report.md (docs/tuning.md, "Outputs").  Each is written whole to a temporary file and renamed."""
from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np
import yaml

from .cost import FAILURE_COST
from .tuner import LawResult


def pareto_front(points: list) -> list:
    """The non-dominated [tracking, chattering] pairs (both minimised), by tracking."""
    healthy = sorted({(p[0], p[1]) for p in points if p[0] is not None and math.isfinite(p[0])
                      and math.isfinite(p[1])})
    front, best_chattering = [], math.inf
    for tracking, chattering in healthy:
        if chattering < best_chattering:
            front.append([tracking, chattering])
            best_chattering = chattering
    return front


def law_entry(r: LawResult) -> dict:
    points = r.main.points + [p for s in r.sweeps for p in s.points]
    return {
        "label": r.problem.law,
        "evaluations": r.main.evaluations,
        "sweep_evaluations": sum(s.evaluations for s in r.sweeps),
        "dimensions": [d.name for d in r.problem.space.dimensions],
        "default_cost": r.default["cost"],
        "tuned_cost": r.main.best_cost,
        "default": r.default,
        "tuned": r.main.best_summary,
        "paper_gains": r.paper or None,
        "heldout": {"default_cost": r.heldout["default"]["cost"], "tuned_cost": r.heldout["tuned"]["cost"],
                    **({"paper_cost": r.heldout["paper"]["cost"]} if "paper" in r.heldout else {}),
                    "scenarios": {name: v["scenarios"] for name, v in r.heldout.items()}},
        "gains": r.tuned_gains,
        "default_gains": r.problem.space.gains(r.problem.space.encode(r.problem.space.defaults)),
        "bounds": {d.name: {"low": d.low, "high": d.high, "scale": d.scale} for d in r.problem.space.dimensions},
        "seeds": {"train": list(r.problem.seeds), "heldout": list(r.problem.heldout[0].study.seeds),
                  "cma": r.main.seed, "sweep_cma": [s.seed for s in r.sweeps]},
        "curve": r.main.curve,
        "sweeps": [{"chattering_weight": s.weight, "evaluations": s.evaluations, "best_cost": s.best_cost,
                    "best": s.best_summary} for s in r.sweeps],
        "pareto": pareto_front(points),
    }


def _json_safe(value):
    if isinstance(value, dict):
        return {str(k): _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value


def _atomic(path: Path, write) -> None:
    temporary = path.with_name(path.name + ".tmp")
    write(temporary)
    os.replace(temporary, path)


def write_all(folder: Path, header: dict, results: list, about: dict) -> dict:
    """about: law -> {"label", "in_paper"} (the generated module's LAWS)."""
    folder.mkdir(parents=True, exist_ok=True)
    document = {**header, "controllers": {
        r.law: {**law_entry(r), "label": about.get(r.law, {}).get("label", r.law),
                "in_paper": bool(about.get(r.law, {}).get("in_paper", False))} for r in results}}
    document = _json_safe(document)
    _atomic(folder / "tuned.yaml", lambda p: p.write_text(
        "# Tuned gains (tune; docs/tuning.md): a gains file for `simulate --gains-file` or a study's gains:\n"
        + yaml.safe_dump({r.law: r.tuned_gains for r in results}, sort_keys=False)))
    _atomic(folder / "tune.json", lambda p: p.write_text(json.dumps(document, indent=1) + "\n"))
    _figures(folder, document)
    _atomic(folder / "report.md", lambda p: p.write_text(report(document)))
    return document


def _figures(folder: Path, doc: dict) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    laws = doc["controllers"]
    fig, ax = plt.subplots(figsize=(7, 4))
    for entry in laws.values():
        curve = np.array(entry["curve"], dtype=float)
        if curve.size:
            ax.step(curve[:, 0], curve[:, 1], where="post", label=entry["label"])
    ax.set_yscale("log")
    ax.set_xlabel("evaluations")
    ax.set_ylabel("best cost so far")
    ax.set_title("Convergence (CMA-ES, training seeds)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    _atomic(folder / "convergence.png", lambda p: fig.savefig(p, dpi=110, format="png"))
    plt.close(fig)

    fig, axes = plt.subplots(1, len(laws), figsize=(3.4 * len(laws), 3.4), squeeze=False)
    for ax, (name, entry) in zip(axes[0], laws.items()):
        front = np.array(entry["pareto"], dtype=float)
        if front.size:
            ax.plot(front[:, 0], front[:, 1], "o-", ms=3, label="non-dominated")
        for key, style in (("default", "s C1"), ("tuned", "* C2")):
            s = entry[key]
            marker, colour = style.split()
            if s.get("tracking") is not None:
                ax.plot(s["tracking"], s["chattering"], marker, color=colour, ms=9,
                        label=key if not s.get("failed") else f"{key} (healthy seeds)")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(entry["label"], fontsize=9)
        ax.set_xlabel("max-joint RMSE after 1 s [rad]")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
        else:
            ax.text(0.5, 0.5, "every evaluation failed", ha="center", transform=ax.transAxes)
    axes[0][0].set_ylabel("torque variation / limit [1/s]")
    fig.tight_layout()
    _atomic(folder / "pareto.png", lambda p: fig.savefig(p, dpi=110, format="png"))
    plt.close(fig)


def _num(x) -> str:
    if x is None:
        return "-"
    if x >= FAILURE_COST:
        return f"{x:.3g} (fails)"
    return f"{x:.3g}"


def _plain(x) -> str:
    return "-" if x is None else f"{x:.3g}"


def _rank(doc: dict, key) -> str:
    """Labels by key (lower first); a law without the number (failed runs only) or at the
    failure cost is listed last, marked."""
    scored, failed = [], []
    for e in doc["controllers"].values():
        value = key(e)
        if value is None or value >= FAILURE_COST:
            failed.append(f"{e['label']} (fails)")
        else:
            scored.append((value, e["label"]))
    return ", ".join([label for _, label in sorted(scored)] + failed)


def rankings(doc: dict) -> list:
    nominal = _scenario_keys(doc)[0]
    lines = [f"* tuned, training cost: {_rank(doc, lambda e: e['tuned_cost'])}",
             f"* tuned, held-out cost: {_rank(doc, lambda e: e['heldout']['tuned_cost'])}",
             f"* default (robot set), held-out cost: {_rank(doc, lambda e: e['heldout']['default_cost'])}"]
    if any(e["heldout"].get("paper_cost") is not None for e in doc["controllers"].values()):
        lines.append(f"* the paper's gains (Table 2), held-out cost: "
                     f"{_rank(doc, lambda e: e['heldout'].get('paper_cost'))}")
    lines += [(f"* tuned, training, by the max-joint RMSE after 1 s alone: "
              f"{_rank(doc, lambda e: e['tuned'].get('tracking'))}"),
              (f"* tuned, held-out {nominal} (held-out seeds, the study's duration), by the RMSE alone: "
              f"{_rank(doc, lambda e: e['heldout']['scenarios']['tuned'][nominal].get('tracking'))}")]
    return lines


def report(doc: dict) -> str:
    laws = doc["controllers"]
    setup = (f"CMA-ES (pycma {doc['cma_version']}), {doc['budget']} evaluations per controller (the same for every "
             f"law), seed {doc['seed']}; training seeds {doc['train_seeds']}, {doc['duration']} s per training run; "
             f"held-out seeds {doc['heldout_seeds']}; executor: {doc['executor']}; wall time "
             f"{doc['wall_seconds']:.0f} s. The cost (docs/tuning.md): {doc['cost']['definition']}")
    lines = [f"# Tune of {doc['study']}", "", setup, "",
             "## Training and held-out cost, default vs tuned", "",
             "| controller | dims | default | tuned | held-out default | held-out tuned | tuned no worse on held-out? |",
             "|---|---|---|---|---|---|---|"]
    for e in laws.values():
        h = e["heldout"]
        better = (h["tuned_cost"] is not None and h["default_cost"] is not None and h["tuned_cost"] <= h["default_cost"])
        lines.append(f"| {e['label']} | {len(e['dimensions'])} | {_num(e['default_cost'])} | {_num(e['tuned_cost'])} | "
                     f"{_num(h['default_cost'])} | {_num(h['tuned_cost'])} | {'yes' if better else 'NO'} |")
    lines += ["", "Held-out scenarios (cost of each, default / tuned):", "",
              "| controller | " + " | ".join(_scenario_keys(doc)) + " |",
              "|---|" + "---|" * len(_scenario_keys(doc))]
    for e in laws.values():
        sc = e["heldout"]["scenarios"]
        cells = [f"{_num(sc['default'][k]['cost'])} / {_num(sc['tuned'][k]['cost'])}" for k in _scenario_keys(doc)]
        lines.append(f"| {e['label']} | " + " | ".join(cells) + " |")
    worse = [e["label"] for e in laws.values() if e["heldout"]["tuned_cost"] is not None and
             e["heldout"]["default_cost"] is not None and e["heldout"]["tuned_cost"] > e["heldout"]["default_cost"]]
    lines += ["", ("On the mean held-out cost the tuned gains are no worse than the defaults for every law."
                   if not worse else f"On the mean held-out cost the tuned gains are WORSE than the defaults for: "
                   f"{', '.join(worse)}.")]
    regressions = _regressions(doc)
    lines += ["", "Held-out scenarios where the tuned gains cost more than the defaults: "
              + ("; ".join(regressions) if regressions else "none") + "."]
    lines += ["", "## Rankings (best first)", ""] + rankings(doc)
    lines += ["", "## Is BFASMC-NN better at its best?", "", verdict(doc), "",
              "## Tracking and chattering of the tuned gains (training)", "",
              "| controller | max-joint RMSE after 1 s [rad] | torque variation / limit [1/s] | time at limit |",
              "|---|---|---|---|"]
    for e in laws.values():
        t = e["tuned"]
        lines.append(f"| {e['label']} | {_plain(t.get('tracking'))} | {_plain(t.get('chattering'))} | "
                     f"{_plain(t.get('saturation'))} |")
    lines += ["", "## Tuned gains", ""]
    for e in laws.values():
        lines.append(f"* {e['label']}: " + ", ".join(f"{k} = {_fmt(v)}" for k, v in e["gains"].items()))
    lines += ["", "![convergence](convergence.png)", "", "![Pareto fronts](pareto.png)", ""]
    return "\n".join(lines)


def _fmt(v) -> str:
    return "[" + ", ".join(f"{x:.4g}" for x in v) + "]" if isinstance(v, list) else f"{v:.4g}"


def _regressions(doc: dict) -> list:
    """'law: scenario (default -> tuned), ...' where the tuned gains cost more."""
    out = []
    for e in doc["controllers"].values():
        sc = e["heldout"]["scenarios"]
        worse = [f"{k} ({_num(sc['default'][k]['cost'])} -> {_num(sc['tuned'][k]['cost'])})" for k in sc["tuned"]
                 if sc["tuned"][k]["cost"] is not None and sc["default"][k]["cost"] is not None
                 and sc["tuned"][k]["cost"] > sc["default"][k]["cost"]]
        if worse:
            out.append(f"{e['label']}: {', '.join(worse)}")
    return out


def _scenario_keys(doc: dict) -> list:
    first = next(iter(doc["controllers"].values()))
    return list(first["heldout"]["scenarios"]["default"])


def verdict(doc: dict) -> str:
    laws = doc["controllers"]
    if "bfasmc_nn" not in laws:
        return "BFASMC-NN was not tuned in this run."
    b = laws["bfasmc_nn"]
    rivals = {n: e for n, e in laws.items() if n != "bfasmc_nn" and e["in_paper"]}
    parts = []
    for e in rivals.values():
        for where, key in (("training", lambda x: x["tuned_cost"]), ("held-out", lambda x: x["heldout"]["tuned_cost"])):
            mine, theirs = key(b), key(e)
            if mine is None or theirs is None:
                continue
            word = "better than" if mine < theirs else "not better than"
            parts.append(f"on the {where} scenarios tuned BFASMC-NN ({_num(mine)}) is {word} tuned {e['label']} "
                         f"({_num(theirs)})")
    if not parts:
        return "No comparison: the paper's other laws were not tuned in this run."
    wins = sum(" is better than " in p for p in parts)
    head = ("Yes: at its best BFASMC-NN beats the paper's other laws under this cost: " if wins == len(parts) else
            "No: at its best BFASMC-NN beats none of the paper's other laws under this cost: " if wins == 0 else
            "Not clearly: tuned BFASMC-NN wins some of these comparisons and loses others: ")
    return head + "; ".join(parts) + ". (Cost, not raw RMSE: the chattering and saturation terms count.)"
