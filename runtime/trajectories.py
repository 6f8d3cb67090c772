"""Reference trajectories (positions, velocities, accelerations, analytic), the tip position,
the planar arm's inverse kinematics and the Monte Carlo workspace of eq. (41)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .models import RobotFiles, python_model, robot_data


@dataclass(frozen=True)
class Reference:
    """qr, dqr, ddqr sampled at the times t: arrays (N, n)."""
    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray


def cycloid(t: np.ndarray, q0, qf, te: float) -> Reference:
    """Eq. (42): q(t) = q0 + (qf - q0) (t/te - sin(2 pi t/te) / (2 pi)), held at qf after te.
    Velocity and acceleration are zero at both ends."""
    q0, qf = np.asarray(q0, dtype=float), np.asarray(qf, dtype=float)
    tau = np.clip(np.asarray(t, dtype=float) / te, 0.0, 1.0)[:, None]
    moving = ((t >= 0) & (t <= te))[:, None]
    phase = 2.0 * math.pi * tau
    s = tau - np.sin(phase) / (2.0 * math.pi)
    ds = np.where(moving, (1.0 - np.cos(phase)) / te, 0.0)
    dds = np.where(moving, 2.0 * math.pi * np.sin(phase) / te ** 2, 0.0)
    span = qf - q0
    return Reference(np.asarray(t), q0 + span * s, span * ds, span * dds)


def tip_position(robot: RobotFiles, q) -> np.ndarray:
    """(x, y, z) of the end effector for joint angles q (n,) or (N, n)."""
    pose = python_model(robot).end_effector_pose(np.asarray(q, dtype=float))
    return pose[..., :3, 3]


def elbow_up_ik(robot: RobotFiles, target_xy) -> np.ndarray:
    """The elbow-up (q2 >= 0) solution of the generated planar-2R inverse kinematics."""
    q1_up, q2_up, _, _, reach = python_model(robot).inverse_kinematics(np.asarray(target_xy, dtype=float))
    if reach < 0:
        raise ValueError(f"target {target_xy} is out of reach of {robot.name}")
    return np.array([q1_up, q2_up])


def sample_workspace(robot: RobotFiles, samples: int = 10_000, seed: int = 0):
    """Eq. (41), read as uniform sampling: q_i = q_min + (q_max - q_min) U(0, 1).  The
    paper writes randn(0, 1) but describes a range between the joint limits; a normal draw
    would put about 32 % of the samples outside it.  Returns (q (S, n), tip xyz (S, 3))."""
    data = robot_data(robot.robot_file)
    rng = np.random.default_rng(seed)
    q = data.q_min + (data.q_max - data.q_min) * rng.random((samples, data.dof))
    return q, tip_position(robot, q)
