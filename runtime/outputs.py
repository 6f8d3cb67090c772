"""Files of a study: the time series as CSV and metrics.json."""
from __future__ import annotations

import json
import math
from dataclasses import asdict
from pathlib import Path

import numpy as np

from . import gains
from .plant import StickSlip
from .simulate import MAX_SUBSTEP, Run


def csv_stride(dt: float, every: float | None) -> int:
    """Write one row per `every` seconds (default 1 ms, i.e. every sample at 1 kHz)."""
    return max(1, int(round((every or 1e-3) / dt)))


def write_timeseries(run: Run, path: Path, stride: int) -> Path:
    n = run.q.shape[1]
    e = run.qr - run.q
    columns = [run.t[:, None], run.qr, run.q, e, run.dq, run.tau_applied]
    names = ["t"] + [f"{prefix}{j + 1}" for prefix in ("qr", "q", "e", "dq", "tau") for j in range(n)]
    table = np.hstack(columns)[::stride]
    header = ",".join(names)
    np.savetxt(path, table, delimiter=",", header=header, comments="", fmt="%.10g")
    return path


def settings_block(runs: list[Run], extra: dict | None = None) -> dict:
    """Everything a reader needs to rerun the study."""
    run = runs[0]
    scenario = run.scenario
    friction = StickSlip.from_robot(scenario.robot)
    block = {
        **run.settings.describe(),
        "max_rk4_step_s": MAX_SUBSTEP,
        "duration_s": scenario.duration,
        "initial_q_rad": list(scenario.q0), "initial_dq_rad_s": list(scenario.dq0),
        "disturbances": scenario.disturbances.describe(),
        "plant_mass_inertia_scale": scenario.mass_scale,
        "plant_torque_limit_scale": list(scenario.limit_scale),
        "controller_robot": scenario.robot.name,
        "friction_model": "Fv dq + (Fc + (Fs - Fc) exp(-(dq/vs)^2)) tanh(dq/eps)",
        "friction": {k: v for k, v in asdict(friction).items()},
        "input_gains": gains.describe(run.settings.gains, scenario.robot, {r.law: r.params for r in runs}),
        "controller_params": {r.law: _jsonable(r.params) for r in runs},
    }
    block.update(extra or {})
    return block


def _jsonable(value):
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, (np.ndarray, list, tuple)):
        return [_jsonable(v) for v in np.asarray(value).tolist()] if np.ndim(value) else _jsonable(float(value))
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, (np.integer, np.bool_)):
        return value.item()
    return value


def write_metrics(path: Path, content: dict) -> Path:
    path.write_text(json.dumps(_jsonable(content), indent=2) + "\n")
    return path
