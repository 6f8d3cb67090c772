"""Logs for `identify fit`: reading and checking the CSV, and turning it into the samples the
fit uses (docs/identification.md, "The log").

Columns: `t, q1..qn, tau1..taun` (any order), optionally `dq1..dqn` and `ddq1..ddqn`.  Without
accelerations, q (or the logged dq) is differentiated by a zero-phase filter: a 4th-order
Butterworth low-pass applied forwards and backwards (scipy's filtfilt), then central
differences; the torque goes through the same filter, so that both sides of tau = Y beta are
filtered alike (Gautier's parallel filtering), and the rows are decimated to twice the cutoff
(the filtered signals carry nothing above it; rows a Nyquist interval apart have nearly
independent residuals, which keeps the standard deviations honest).  simulate's own
timeseries CSV is a log as it stands: its `qr` and `e` columns are ignored.

Two corrections for closed-loop logs: a torque held by a digital controller over `hold`
seconds after its sample is paired with the motion in the middle of the hold (where the held
torque equals the mean dynamics to second order), and rows where a joint moves slower than
`min_speed` are left out of that joint's equations (near rest the friction is stick-slip, not
viscous + Coulomb).
"""
from __future__ import annotations

import csv
import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

#: simulate's timeseries columns that are not part of a log (the reference, the error).
SIMULATE_COLUMNS = ("qr", "e")
#: The default cutoff, as a fraction of the sample rate.  Closed-loop torques are broadband
#: (Coulomb switching, the feedback), and the filter's error on the fit is its attenuation of
#: them; a twentieth of the rate (500 Hz at simulate's 10 kHz) keeps it below 1e-7.
CUTOFF_FRACTION = 1 / 20
FILTER_ORDER = 4
#: rad/s (m/s): below this a joint's rows are dropped; 5x the simulator's Stribeck velocity
#: (0.1 rad/s, runtime/plant.py), where its static peak is e^-25 of Fs - Fc.
MIN_SPEED = 0.5
UNIFORM = 1e-6       # relative spread of the sample interval a filter accepts


class LogError(ValueError):
    """A log that cannot be fitted; the message names the file and what is wrong."""


@dataclass(frozen=True)
class Processing:
    """How a log became the fit's samples (written to identified.json and the report)."""
    derivatives: str          # "logged", "from dq" or "from q"
    cutoff_hz: float | None   # the zero-phase low-pass (None: no filter, the log's derivatives)
    decimation: int           # every decimation-th row is kept
    hold_s: float             # torque hold the motion is shifted by half of
    min_speed: float          # rows slower than this are dropped, per joint
    sample_rate_hz: float

    def describe(self) -> dict:
        return asdict(self)


def columns(n: int) -> dict:
    return {k: [f"{k}{i + 1}" for i in range(n)] for k in ("q", "dq", "ddq", "tau", *SIMULATE_COLUMNS)}


def read_log(path: Path, n: int) -> dict:
    """t, q, tau and, when logged, dq and ddq ((N,) or (N, n)); "simulate": whether the file is
    simulate's timeseries CSV (it has the qr columns)."""
    named = columns(n)
    with open(path, newline="") as handle:
        rows = list(csv.reader(handle))
    if not rows:
        raise LogError(f"{path}: the log is empty")
    header = [h.strip() for h in rows[0]]
    required = ["t"] + named["q"] + named["tau"]
    optional = [c for k in ("dq", "ddq", *SIMULATE_COLUMNS) for c in named[k] if c in header]
    missing, extra = [c for c in required if c not in header], [c for c in header if c not in required + optional]
    present = {k: [c in header for c in named[k]] for k in ("dq", "ddq")}
    partial = [k for k, flags in present.items() if any(flags) and not all(flags)]
    if missing or extra or partial or (all(present["ddq"]) and not all(present["dq"])):
        raise LogError(f"{path}: expected the columns t, q1..q{n}, tau1..tau{n}, optionally dq1..dq{n} "
                       f"and ddq1..ddq{n} (ddq only with dq)" + (f"; missing {', '.join(missing)}" if missing else "")
                       + (f"; not expected {', '.join(extra)}" if extra else "")
                       + (f"; only some of the {' and '.join(partial)} columns" if partial else ""))
    try:
        table = np.array([[float(x) for x in row] for row in rows[1:] if row], dtype=float)
    except ValueError as error:
        raise LogError(f"{path}: a value is not a number ({error})") from None
    bad = np.flatnonzero(~np.all(np.isfinite(table), axis=1)) if table.size else []
    if len(bad):
        raise LogError(f"{path}: line {int(bad[0]) + 2} has a NaN or infinite value")
    if len(table) < 2:
        raise LogError(f"{path}: {len(table)} rows, too few for a fit")
    log = {"t": table[:, header.index("t")], "simulate": "qr1" in header}
    for k in ("q", "dq", "ddq", "tau"):
        if all(c in header for c in named[k]):
            log[k] = np.column_stack([table[:, header.index(c)] for c in named[k]])
    if np.any(np.diff(log["t"]) <= 0):
        raise LogError(f"{path}: the times t are not increasing")
    return log


def simulate_hold(log_path: Path) -> float:
    """The control period of the study that wrote a simulate log (metrics.json beside it):
    simulate holds each torque over one period."""
    metrics = Path(log_path).with_name("metrics.json")
    try:
        return float(json.loads(metrics.read_text())["settings"]["control_period_s"])
    except (OSError, KeyError, TypeError, ValueError):
        raise LogError(f"{log_path}: a simulate log (it has the qr columns) without its metrics.json "
                       "beside it: give the torque hold with --hold (the study's dt)") from None


def prepare(log: dict, cutoff: float | None = None, hold: float = 0.0,
            min_speed: float = MIN_SPEED) -> tuple[dict, Processing]:
    """The fit's samples: t, q, dq, ddq, tau and keep ((N, n): the rows of each joint's
    equation that the fit uses)."""
    if hold < 0 or min_speed < 0:
        raise LogError(f"the hold ({hold:g} s) and the minimum speed ({min_speed:g}) cannot be negative")
    t = log["t"]
    step = float(np.median(np.diff(t)))
    rate = float(f"{1.0 / step:.12g}")      # 10000, not 10000.0000000011
    if "ddq" in log and cutoff is None:
        samples, derivatives, decimation = {k: log[k] for k in ("q", "dq", "ddq", "tau")}, "logged", 1
    else:
        if np.max(np.abs(np.diff(t) - step)) > UNIFORM * step:
            raise LogError("differentiating the log needs uniform sampling: the intervals of t vary")
        cutoff = CUTOFF_FRACTION * rate if cutoff is None else float(cutoff)
        if not 0 < cutoff < rate / 2:
            raise LogError(f"the cutoff {cutoff:g} Hz is not between 0 and the log's Nyquist frequency {rate / 2:g} Hz")
        samples, derivatives = differentiated(log, step, cutoff), ("from dq" if "dq" in log else "from q")
        decimation = max(1, int(rate / (2 * cutoff)))
    samples = {"t": t, **samples}
    if hold:
        samples = shifted(samples, hold / 2)
    reach = math.ceil(rate / cutoff) if cutoff else 0     # one cutoff period: how far the filter smears
    samples["keep"] = moving(samples["dq"], min_speed, reach)
    chosen = np.arange(reach, len(samples["t"]) - reach, decimation)     # and filtfilt's end transients
    samples = {k: v[chosen] for k, v in samples.items()}
    return samples, Processing(derivatives, cutoff, decimation, float(hold), float(min_speed), rate)


def moving(dq: np.ndarray, min_speed: float, reach: int) -> np.ndarray:
    """(N, n): joint j at least min_speed fast, and so within `reach` rows on either side (a
    filtered torque there still carries some of the stick-slip friction near rest)."""
    slow = (np.abs(dq) < min_speed).astype(float)
    window = np.ones(2 * reach + 1)
    return np.column_stack([np.convolve(column, window, mode="same") == 0 for column in slow.T])


def differentiated(log: dict, step: float, cutoff: float) -> dict:
    """q, dq, ddq, tau through the zero-phase low-pass; dq and ddq by central differences of
    the filtered q (or the filtered logged dq)."""
    # imported here: 1-2 s of import that `identify plan` and `--version` do without
    from scipy.signal import butter, filtfilt

    b, a = butter(FILTER_ORDER, cutoff / (0.5 / step))

    def low_pass(x):
        return filtfilt(b, a, x, axis=0)

    def derivative(x):
        return np.gradient(x, step, axis=0, edge_order=2)

    q = low_pass(log["q"])
    dq = low_pass(log["dq"]) if "dq" in log else derivative(q)
    return {"q": q, "dq": dq, "ddq": derivative(dq), "tau": low_pass(log["tau"])}


def shifted(samples: dict, delay: float) -> dict:
    """The motion at t + delay (linear interpolation between rows), the torque at t: a
    torque held from its sample for 2 delay is paired with the middle of its hold."""
    t = samples["t"]
    inside = t + delay <= t[-1]
    moved = {k: np.column_stack([np.interp(t[inside] + delay, t, column) for column in samples[k].T])
             for k in ("q", "dq", "ddq")}
    return {"t": t[inside], **moved, "tau": samples["tau"][inside]}
