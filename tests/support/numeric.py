"""Plain numpy helpers the tests share, independent of Talon's mechanics: one RK4 step with
the torque held, and a DH row's homogeneous transform (real or complex, for complex steps)."""
from __future__ import annotations

import numpy as np


def rk4_step(acceleration, q, dq, tau, h):
    """(q, dq) after one classic RK4 step of h with the torque held: acceleration(q, dq, tau)."""
    q, dq = np.asarray(q, dtype=float), np.asarray(dq, dtype=float)
    a1 = acceleration(q, dq, tau)
    v2 = dq + h / 2 * a1
    a2 = acceleration(q + h / 2 * dq, v2, tau)
    v3 = dq + h / 2 * a2
    a3 = acceleration(q + h / 2 * v2, v3, tau)
    v4 = dq + h * a3
    a4 = acceleration(q + h * v3, v4, tau)
    return q + h / 6 * (dq + 2 * v2 + 2 * v3 + v4), dq + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)


def _rx(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]], dtype=complex)


def _rz(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]], dtype=complex)


def _tr(x, y, z):
    T = np.eye(4, dtype=complex)
    T[:3, 3] = x, y, z
    return T


def dh_transform(convention: str, joint, q) -> np.ndarray:
    """^{i-1}T_i of a revolute DH row at q (complex): standard Rz(q + offset) Tz(d) Tx(a)
    Rx(alpha), modified Rx(alpha) Tx(a) Rz(q + offset) Tz(d)."""
    assert getattr(joint, "type", "revolute") == "revolute", "revolute DH rows only"
    theta = q + joint.offset
    if convention == "standard":
        return _rz(theta) @ _tr(0, 0, joint.d) @ _tr(joint.a, 0, 0) @ _rx(joint.alpha)
    return _rx(joint.alpha) @ _tr(joint.a, 0, 0) @ _rz(theta) @ _tr(0, 0, joint.d)


def dh_frames(robot, q) -> list[np.ndarray]:
    """[^0T_1, ..., ^0T_n] (complex) by multiplying the robot file's DH transforms."""
    T, frames = np.eye(4, dtype=complex), []
    for joint, qi in zip(robot.joints, q):
        T = T @ dh_transform(robot.dh, joint, qi)
        frames.append(T)
    return frames
