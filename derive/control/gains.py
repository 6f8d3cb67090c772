"""Robot-aware default gains, computed at derivation from the robot itself (docs/gains.md).

Three quantities of the robot, each over a grid of its joint-limit box, come from the derived
model evaluated numerically (the lowered mass_matrix and gravity_torque programs):

* [g_min_i, g_max_i], the range of (M(q)^-1)_ii: the input gain a per-joint law sees;
* m_max_i, the largest M(q)_ii: the inertia a model-based law's feedback pushes;
* G_max_i, the largest |G_i(q)|: what gravity takes from the torque limit tau_i.

From them, per joint (E = DESIGN_ERROR, dt the sample time):

    b0 = sqrt(g_min g_max),  delta_m = 1/b0              nominal input gain (geometric centre)
    H = max(tau - G_max, HEADROOM_FLOOR tau)             torque headroom
    w_c = min(sqrt(b0 H / E), W_CAP / dt)                the PD on the estimate uses H at |e| = E
    w_o = OBSERVER_RATIO w_c                             observer faster than the loop it serves
    w_n = min(sqrt(H / (m_max E)), W_DIRECT / dt)        computed torque: M w_n^2 E = H

and each law maps them onto its own fields (RULES).  Only sizes of the robot enter: no
simulation result, no tuning to a study.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from sympy.printing.numpy import NumPyPrinter

from ..codegen.module import free_names

#: Grid evaluations over the whole box (about 201 per joint for 2 joints, as runtime/gains.py).
GRID_EVALUATIONS = 40_000
#: Tracking error at which a law's linear feedback alone uses the whole torque headroom [rad].
DESIGN_ERROR = 0.05
#: Headroom kept when gravity takes (almost) all of a joint's torque limit [-].
HEADROOM_FLOOR = 0.1
#: Observer bandwidth over controller bandwidth (ADRC practice: 3 to 10).
OBSERVER_RATIO = 4.0
#: Controller bandwidths are at most W_CAP/dt, so observers (OBSERVER_RATIO x) stay at
#: w_o dt <= 0.1: at least ten samples per observer time constant.
W_CAP = 0.1 / OBSERVER_RATIO
#: A law without an observer (computed torque, PD + gravity) only needs its own closed loop
#: sampled: its bandwidth is at most W_DIRECT/dt, ten samples per time constant.
W_DIRECT = 0.1
#: Torque limit of the paper's arm [N m]: the anchor of BFASMC-NN's torque-valued gains.
PAPER_TORQUE = 2.0
#: Nominal input gain outside [g_min / WARN_FACTOR, g_max WARN_FACTOR]: derive warns.
WARN_FACTOR = 3.0
#: Significant digits of the computed gains and ranges written into the generated files.
SIGNIFICANT_DIGITS = 10
RULE = ("b0_i = sqrt(g_min_i g_max_i), delta_m_i = 1/b0_i, with [g_min_i, g_max_i] the range of "
        "(M(q)^-1)_ii over a grid of the joint-limit box")


@dataclass(frozen=True)
class RobotRanges:
    """What the rule reads of the robot, per joint, over the grid of the joint-limit box."""
    diag_minv_min: np.ndarray
    diag_minv_max: np.ndarray
    diag_m_max: np.ndarray
    gravity_max: np.ndarray
    points_per_joint: int


@dataclass(frozen=True)
class Design:
    """The per-joint design quantities every law's mapping reads (module docstring)."""
    b0: np.ndarray
    headroom: np.ndarray
    torque_scale: np.ndarray       # finite stand-in for the limit: H + G_max
    wc: np.ndarray
    wo: np.ndarray
    wn: np.ndarray
    ranges: RobotRanges
    dt: float


# ---- the robot's ranges ----------------------------------------------------------------------

def numeric(program):
    """A numpy function of the program's single vector input over a batch of rows: returns
    (batch, output size).  The lowered temporaries are evaluated in order, vectorised."""
    (arg,) = program.spec.inputs
    # order="none": the terms as they are (sorting them is most of the printing time)
    printer = NumPyPrinter({"fully_qualified_modules": False, "strict": False, "order": "none"})
    lines = [f"{s.name} = x[:, {k}]" for k, s in enumerate(arg.symbols)]
    lines += [f"{s.name} = {printer.doprint(e)}" for s, e in program.temporaries]
    outputs = [printer.doprint(e) for e in program.outputs[0]]
    lines.append(f"return [{', '.join(outputs)}]")
    source = "def f(x):\n" + "\n".join(f"    {line}" for line in lines)
    namespace = {name: getattr(np, name) for name in ("sin", "cos", "sqrt", "sign", "abs")}
    exec(compile(source, f"<{program.spec.name}>", "exec"), namespace)   # noqa: S102
    f = namespace["f"]

    def evaluate(x):
        x = np.atleast_2d(np.asarray(x, dtype=float))
        return np.stack([np.broadcast_to(v, (x.shape[0],)) for v in f(x)], axis=-1)
    return evaluate


def grid_points(dof: int) -> int:
    """Points per joint: odd (a symmetric range contains its centre), about GRID_EVALUATIONS
    in total, at least 3."""
    k = max(3, int(round(GRID_EVALUATIONS ** (1.0 / dof))))
    return k if k % 2 else k + 1


def joint_box(robot) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) of the joint-limit box; a joint without limits spans [-pi, pi]."""
    low = np.array([lo if math.isfinite(lo) else -math.pi for lo, _ in (j.limits.q for j in robot.joints)])
    high = np.array([hi if math.isfinite(hi) else math.pi for _, hi in (j.limits.q for j in robot.joints)])
    return low, high


def joint_box_axes(robot) -> tuple[list[np.ndarray], int]:
    """The grid's values per joint (k of them, evenly spaced over the joint-limit box), and k."""
    k = grid_points(robot.dof)
    return [np.linspace(lo, hi, k) for lo, hi in zip(*joint_box(robot))], k


def _grid(axes) -> np.ndarray:
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(axes))


def joint_box_grid(robot) -> tuple[np.ndarray, int]:
    """The grid of the joint-limit box (a joint without limits spans [-pi, pi])."""
    axes, k = joint_box_axes(robot)
    return _grid(axes), k


def inputs_read(program) -> set[int]:
    """Positions of the entries of the program's single vector input that it reads."""
    (arg,) = program.spec.inputs
    read = free_names(program)
    return {k for k, s in enumerate(arg.symbols) if s.name in read}


def over_grid(program, axes) -> np.ndarray:
    """The program over the grid of axes (one array of values per input entry), evaluated
    only where the entries it reads vary: an entry it does not read keeps one value.  A
    reduction of the result (min, max) is then the reduction over the whole grid, exactly,
    and much cheaper: no fixed-base arm's M(q) reads the first joint, so a 6-joint arm's
    117,649 points become 16,807."""
    read = inputs_read(program)
    return numeric(program)(_grid([a if k in read else a[:1] for k, a in enumerate(axes)]))


def robot_ranges(robot, mass_matrix_program, gravity_program) -> RobotRanges:
    axes, k = joint_box_axes(robot)
    n = robot.dof
    M = over_grid(mass_matrix_program, axes).reshape(-1, n, n)
    g = inverse_diagonal(M)
    gravity = np.abs(over_grid(gravity_program, axes))
    return RobotRanges(g.min(axis=0), g.max(axis=0), np.diagonal(M, axis1=-2, axis2=-1).max(axis=0),
                       gravity.max(axis=0), k)


def inverse_diagonal(M: np.ndarray) -> np.ndarray:
    """diag(M^-1) of a batch (N, n, n) of symmetric positive definite matrices: (N, n).

    Cholesky M = L L^T and W = L^-1 by forward substitution, then (M^-1)_ii = sum_k W_ki^2,
    written entry by entry over the whole batch at once: for a 6- or 7-joint arm's 80k-120k
    grid points, numpy's per-matrix LAPACK calls (np.linalg.inv) cost 3-4 times as much.
    The result agrees with the inverse's diagonal to a few units in the 15th digit (the
    written values keep SIGNIFICANT_DIGITS).  A batch with a pivot that is not positive
    (M not numerically positive definite somewhere) takes np.linalg.inv instead."""
    n = M.shape[-1]
    A = np.moveaxis(M, 0, -1)            # A[i, j]: entry (i, j) over the batch, one vector
    L = [[None] * n for _ in range(n)]
    for j in range(n):
        pivot = A[j, j] - sum((L[j][k] * L[j][k] for k in range(j)), np.zeros(len(M)))
        if not np.all(pivot > 0):
            return np.diagonal(np.linalg.inv(M), axis1=-2, axis2=-1)
        L[j][j] = np.sqrt(pivot)
        for i in range(j + 1, n):
            L[i][j] = (A[i, j] - sum((L[i][k] * L[j][k] for k in range(j)), np.zeros(len(M)))) / L[j][j]
    W = [[None] * n for _ in range(n)]
    for i in range(n):
        W[i][i] = 1.0 / L[i][i]
        for j in range(i):
            W[i][j] = -sum(L[i][k] * W[k][j] for k in range(j, i)) * W[i][i]
    return np.stack([sum(W[k][i] * W[k][i] for k in range(i, n)) for i in range(n)], axis=-1)


# ---- the design quantities ------------------------------------------------------------------

def design(ranges: RobotRanges, torque_limits, dt: float) -> Design:
    b0 = np.sqrt(ranges.diag_minv_min * ranges.diag_minv_max)
    w_cap = W_CAP / dt
    limits = np.asarray(torque_limits, dtype=float)
    finite = limits < 1e29        # the pipeline's stand-in for an unlimited joint is 1e30
    headroom = np.where(finite, np.maximum(limits - ranges.gravity_max, HEADROOM_FLOOR * limits), np.inf)
    # an unlimited joint: the headroom the capped bandwidth would use, so scales stay finite
    headroom = np.where(finite, headroom, w_cap ** 2 * DESIGN_ERROR / b0)
    wc = np.minimum(np.sqrt(b0 * headroom / DESIGN_ERROR), w_cap)
    wn = np.minimum(np.sqrt(headroom / (ranges.diag_m_max * DESIGN_ERROR)), W_DIRECT / dt)
    return Design(b0, headroom, headroom + ranges.gravity_max, wc, OBSERVER_RATIO * wc, wn, ranges, dt)


# ---- each law's mapping ---------------------------------------------------------------------

def _ladrc(d: Design) -> dict:
    return {"b0": d.b0, "wc": d.wc, "wo": d.wo}


def _fntsmc_leso(d: Design) -> dict:
    """k1 s + k2 sig^rho(s) = w_c^2 E at s = E, half each: the same torque at |s| = E as
    LADRC's PD at |e| = E (rho keeps its default 0.5)."""
    rho = 0.5
    return {"b0": d.b0, "wo": d.wo, "k1": d.wc ** 2 / 2,
            "k2": d.wc ** 2 * DESIGN_ERROR ** (1 - rho) / 2}


def _bfasmc_nn(d: Design) -> dict:
    """DeltaM = 1/b0; the torque-valued gains (L, delta, eta, w_max) scale with the torque from
    the paper's 2 N m arm; the weight bound is the largest torque limit, not 5x it (the
    paper's 10 N m lets the network wind up beyond what the actuators can apply)."""
    scale = d.torque_scale / PAPER_TORQUE
    largest = float(np.max(d.torque_scale))
    return {"delta_m": 1.0 / d.b0, "L": 0.1 * scale, "delta": 1.0 * scale,
            "eta": 20.0 * largest / PAPER_TORQUE, "w_max": largest, "learn_after_switch": 1.0}


def _computed_torque(d: Design) -> dict:
    return {"wn": d.wn, "zeta": np.ones_like(d.wn)}


def _pd_gravity(d: Design) -> dict:
    """Kp uses the headroom at |e| = E; Kd = 2 sqrt(Kp m_max) (critical at the largest
    inertia), capped so that the fastest velocity pole Kd g_max stays at dt Kd g_max <= 0.5
    (explicit sampling of a stiff damper); Kp capped at sqrt(Kp g_max) <= W_DIRECT/dt (no
    observer to leave room for)."""
    r, w_cap = d.ranges, W_DIRECT / d.dt
    kp = np.minimum(d.headroom / DESIGN_ERROR, w_cap ** 2 / r.diag_minv_max)
    kd = np.minimum(2.0 * np.sqrt(kp * r.diag_m_max), 0.5 / (r.diag_minv_max * d.dt))
    return {"kp": kp, "kd": kd}


#: law name -> mapping of the design quantities onto the law's fields.  A law without an
#: entry keeps its declared defaults in the robot set.
RULES = {"ladrc": _ladrc, "fntsmc_leso": _fntsmc_leso, "bfasmc_nn": _bfasmc_nn,
         "computed_torque": _computed_torque, "pd_gravity": _pd_gravity}

#: Fields every law shares (law.wrap_law), not part of a gain set.
SHARED_FIELDS = ("dt", "tau_max")


def _as_value(field, values):
    """A gain-set value: a list of floats for a vector or matrix field (flattened), a float
    for a scalar field."""
    flat = [float(x) for x in np.ravel(values)]
    return flat[0] if field.shape == () else flat


def declared_set(law) -> dict:
    """The law's declared defaults (Table 2 for the paper's laws): the `paper` set."""
    return {f.name: _as_value(f, f.default) for f in law.params if f.name not in SHARED_FIELDS}


def rounded(values):
    """Computed values to SIGNIFICANT_DIGITS: the generated files stay byte-identical across
    machines whose libm or LAPACK differ in the last bits of sin, cos or a matrix inverse."""
    return np.array([float(f"{x:.{SIGNIFICANT_DIGITS}g}") for x in np.ravel(values)]).reshape(np.shape(values))


def robot_set(law, d: Design) -> dict:
    values = declared_set(law)
    rule = RULES.get(law.name)
    for name, value in (rule(d) if rule else {}).items():
        field = next(f for f in law.params if f.name == name)
        value = rounded(np.broadcast_to(value, (field.size,)) if field.shape else value)
        values[name] = _as_value(field, value)
    return values


def gain_sets(laws, d: Design) -> dict:
    """{"robot": {law: {field: value}}, "paper": {...}} over every field but dt and tau_max."""
    return {"robot": {law.name: robot_set(law, d) for law in laws},
            "paper": {law.name: declared_set(law) for law in laws}}


def input_gain_range(ranges: RobotRanges) -> dict:
    return {"diag_Minv_min": [float(x) for x in rounded(ranges.diag_minv_min)],
            "diag_Minv_max": [float(x) for x in rounded(ranges.diag_minv_max)],
            "grid_points_per_joint": int(ranges.points_per_joint), "rule": RULE}


def nominal_input_gains(values: dict) -> tuple[str, list[float]] | None:
    """(field, b per joint) of a law's gain set: b0, or 1/delta_m; None if it has neither."""
    if "b0" in values:
        return "b0", list(np.ravel(values["b0"]))
    if "delta_m" in values:
        return "delta_m", [1.0 / x for x in np.ravel(values["delta_m"])]
    return None


def input_gain_warnings(robot_name: str, sets: dict, ranges: RobotRanges) -> list[str]:
    """One line per (gain set, law) whose nominal input gain leaves [g_min/3, 3 g_max] on
    some joint; the joint furthest out is named."""
    lines = []
    for set_name, laws in sets.items():
        for law_name, values in laws.items():
            found = nominal_input_gains(values)
            if found is None:
                continue
            field, gains = found
            worst = None
            for i, b in enumerate(gains):
                low, high = ranges.diag_minv_min[i], ranges.diag_minv_max[i]
                for factor, side, bound, word in ((low / b, "below", low, "min"),
                                                  (b / high, "above", high, "max")):
                    if factor > WARN_FACTOR and (worst is None or factor > worst[0]):
                        worst = (factor, side, bound, word, i, b)
            if worst:
                factor, side, bound, word, i, b = worst
                shown = f"{field} = {_short(1 / b)} (1/{field} = {_short(b)})" if field == "delta_m" \
                    else f"{field} = {_short(b)}"
                lines.append(f"{robot_name}: gain set {set_name}: {law_name} {shown} is {factor:.1f}x "
                             f"{side} diag(M^-1) {word} {_short(bound)} (joint {i + 1})")
    return lines


def _short(x: float) -> str:
    return f"{x:.4g}"
