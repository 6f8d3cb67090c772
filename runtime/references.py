"""A study's reference (and its initial state) as a function of time, for a robot of n joints.

Types (docs/studies.md): sinusoid, cycloid, quintic, waypoints, csv, task.  Each gives q, dq and
ddq analytically or from a spline, held at the last value after the end."""
from __future__ import annotations

import csv
import math

import numpy as np
from scipy.interpolate import CubicSpline

from . import trajectories
from .models import RobotFiles, python_model
from .trajectories import Reference


def initial_and_reference(study, robot: RobotFiles, n: int, fail):
    """(q0, dq0, reference(t) -> Reference); initial state by default: the reference at
    t = 0, at rest."""
    spec = study.reference
    build = _BUILDERS[spec["type"]]
    reference = build(study, spec, robot, n, fail)
    q_start = reference(np.zeros(1)).q[0]
    q0 = _vector(study.initial.get("q", q_start), n, "initial.q", fail)
    dq0 = _vector(study.initial.get("dq", 0.0), n, "initial.dq", fail)
    return tuple(float(x) for x in q0), tuple(float(x) for x in dq0), reference


def _vector(value, n: int, where: str, fail) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.ndim == 0:
        return np.full(n, float(array))
    if array.size != n:
        fail(where, f"expected {n} numbers (one per joint) or one number, got {array.size}")
    return array.reshape(n)


def _phase(phi: float) -> tuple[float, float]:
    """(sin, cos) of a phase, exact at multiples of pi/2 (so that a phase of pi/2 gives cos
    itself, bit for bit)."""
    k = phi / (math.pi / 2)
    if abs(k - round(k)) < 1e-12:
        return [(0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (-1.0, 0.0)][int(round(k)) % 4]
    return math.sin(phi), math.cos(phi)


def sinusoid(t, amplitude, frequency, phase, offset) -> Reference:
    """q_i(t) = offset_i + amplitude_i sin(2 pi frequency_i t + phase_i)."""
    t = np.asarray(t, dtype=float)
    q, dq, ddq = [], [], []
    for a, f, phi, c in zip(amplitude, frequency, phase, offset):
        w = 2 * math.pi * f
        s, co = np.sin(w * t), np.cos(w * t)
        sp, cp = _phase(phi)
        value, slope = s * cp + co * sp, co * cp - s * sp
        q.append(c + a * value)
        dq.append(a * w * slope)
        ddq.append(-(a * w * w) * value)
    return Reference(t, np.stack(q, axis=1), np.stack(dq, axis=1), np.stack(ddq, axis=1))


def quintic(t, q0, qf, te: float) -> Reference:
    """Rest-to-rest quintic s = 10 tau^3 - 15 tau^4 + 6 tau^5, tau = t/te, held after te."""
    q0, qf = np.asarray(q0, dtype=float), np.asarray(qf, dtype=float)
    t = np.asarray(t, dtype=float)
    tau = np.clip(t / te, 0.0, 1.0)[:, None]
    moving = ((t >= 0) & (t <= te))[:, None]
    s = tau ** 3 * (10 - 15 * tau + 6 * tau ** 2)
    ds = np.where(moving, 30 * tau ** 2 * (1 - tau) ** 2 / te, 0.0)
    dds = np.where(moving, 60 * tau * (1 - tau) * (1 - 2 * tau) / te ** 2, 0.0)
    span = qf - q0
    return Reference(t, q0 + span * s, span * ds, span * dds)


def spline(times, points, clamped: bool = True):
    """A C2 cubic spline through (times, points (K, n)), zero velocity at both ends when
    clamped, held at the last point afterwards."""
    curve = CubicSpline(times, points, axis=0, bc_type="clamped" if clamped else "not-a-knot")
    end = times[-1]

    def reference(t):
        t = np.asarray(t, dtype=float)
        inside = np.clip(t, times[0], end)
        after = (t > end)[:, None]
        return Reference(t, curve(inside), np.where(after, 0.0, curve(inside, 1)), np.where(after, 0.0, curve(inside, 2)))
    return reference


def _sinusoid(study, spec, robot, n, fail):
    fields = {k: _vector(spec.get(k, 0.0), n, f"reference.{k}", fail)
              for k in ("amplitude", "frequency", "phase", "offset")}
    return lambda t: sinusoid(t, fields["amplitude"], fields["frequency"], fields["phase"], fields["offset"])


def _end_points(spec, n, fail):
    return (_vector(spec["from"], n, "reference.from", fail), _vector(spec["to"], n, "reference.to", fail))


def _cycloid(study, spec, robot, n, fail):
    q0, qf = _end_points(spec, n, fail)
    return lambda t: trajectories.cycloid(t, q0, qf, spec["duration"])


def _quintic(study, spec, robot, n, fail):
    q0, qf = _end_points(spec, n, fail)
    return lambda t: quintic(t, q0, qf, spec["duration"])


def _waypoints(study, spec, robot, n, fail):
    times = np.array([t for t, _ in spec["points"]])
    for i, (_, q) in enumerate(spec["points"]):
        if len(q) != n:
            fail(f"reference.points[{i}].q", f"expected {n} joint angles, got {len(q)}")
    return spline(times, np.array([q for _, q in spec["points"]], dtype=float))


def _csv(study, spec, robot, n, fail):
    path = study.path(spec["file"])
    try:
        with open(path, newline="") as handle:
            rows = list(csv.reader(handle))
    except OSError as exc:
        fail("reference.file", f"cannot read {path}: {exc.strerror or exc}")
    if not rows:
        fail("reference.file", f"{path} is empty")
    header = [h.strip() for h in rows[0]]
    names = ["t"] + [f"q{i + 1}" for i in range(n)]
    with_dq = names + [f"dq{i + 1}" for i in range(n)]
    with_ddq = with_dq + [f"ddq{i + 1}" for i in range(n)]
    if header not in (names, with_dq, with_ddq):
        fail("reference.file", f"{path}: expected the columns {','.join(names)} (optionally dq1..dq{n}, then "
             f"ddq1..ddq{n}), got {','.join(header)[:200]}")
    try:
        table = np.array([[float(x) for x in row] for row in rows[1:] if row], dtype=float)
    except ValueError as exc:
        fail("reference.file", f"{path}: a value is not a number ({exc})")
    if len(table) < 2:
        fail("reference.file", f"{path}: expected at least 2 rows, got {len(table)}")
    if not np.all(np.isfinite(table)):
        row = int(np.flatnonzero(~np.all(np.isfinite(table), axis=1))[0]) + 2
        fail("reference.file", f"{path}: line {row} has a NaN or infinite value")
    times = table[:, 0]
    if not np.all(np.diff(times) > 0):
        fail("reference.file", f"{path}: the times in column t must increase")
    if len(header) == len(names):
        return spline(times, table[:, 1:], clamped=False)
    return _sampled(times, table, n, len(header) == len(with_ddq))


def _sampled(times, table, n, has_ddq):
    """Linear interpolation of logged q, dq (and ddq; else the slope of dq)."""
    q, dq = table[:, 1:1 + n], table[:, 1 + n:1 + 2 * n]
    ddq = table[:, 1 + 2 * n:1 + 3 * n] if has_ddq else np.gradient(dq, times, axis=0)

    def reference(t):
        t = np.asarray(t, dtype=float)
        column = lambda a: np.stack([np.interp(t, times, a[:, i]) for i in range(n)], axis=1)  # noqa: E731
        return Reference(t, column(q), column(dq), column(ddq))
    return reference


def _task(study, spec, robot, n, fail):
    """The end effector to a target: the joint angles from inverse kinematics (the generated
    analytic one of a planar 2R arm for a 2-D target, else damped least squares on the
    generated pose and Jacobian), then a cycloid over the duration."""
    from .plan import robot_files  # (plan imports this module)
    name = spec.get("robot")
    kinematics = robot if name is None else robot_files(study, name, "reference.robot")
    start = _vector(spec.get("from", study.initial.get("q", 0.0)), n, "reference.from", fail)
    target = np.asarray(spec["target"], dtype=float).reshape(-1)
    model = python_model(kinematics)
    try:
        if target.size == 2 and hasattr(model, "inverse_kinematics"):
            goal = _analytic(model, target, spec.get("elbow", "up"))
        elif target.size in (2, 3):
            goal = numeric_ik(model, target, start)
        else:
            fail("reference.target", f"expected 2 (planar) or 3 numbers, got {target.size}")
    except ValueError as exc:
        fail("reference.target", str(exc))
    if goal.size != n:
        fail("reference.robot", f"{kinematics.name} has {goal.size} joints, the study's robot {n}")
    return lambda t: trajectories.cycloid(t, start, goal, spec["duration"])


def _analytic(model, target, elbow: str) -> np.ndarray:
    q1_up, q2_up, q1_down, q2_down, reach = model.inverse_kinematics(target)
    if reach < 0:
        raise ValueError(f"the target {target.tolist()} is out of reach")
    return np.array([q1_up, q2_up] if elbow == "up" else [q1_down, q2_down])


def numeric_ik(model, target, start, iterations: int = 500, tolerance: float = 1e-10) -> np.ndarray:
    """Damped least squares on the tip position (x, y or x, y, z in the world frame)."""
    q, k, damping = np.array(start, dtype=float), target.size, 1e-3
    for _ in range(iterations):
        error = target - model.end_effector_pose(q)[:k, 3]
        if np.linalg.norm(error) < tolerance:
            return q
        J = model.jacobian(q)[:k]
        q = q + J.T @ np.linalg.solve(J @ J.T + damping ** 2 * np.eye(k), error)
    raise ValueError(f"inverse kinematics did not reach the target {target.tolist()} "
                     f"(closest {np.linalg.norm(error):.3g} m away)")


_BUILDERS = {"sinusoid": _sinusoid, "cycloid": _cycloid, "quintic": _quintic,
             "waypoints": _waypoints, "csv": _csv, "task": _task}
