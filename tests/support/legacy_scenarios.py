"""The paper's studies as they were written in code before they became study files
(runtime/studies/*.yaml): the oracle of the test that the shipped study files reproduce them
to the last bit.  Modelling choices: docs/runtime.md."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from talon_robotics.runtime import trajectories
from talon_robotics.runtime.models import embedded
from talon_robotics.runtime.scenarios import Scenario
from talon_robotics.runtime.trajectories import Reference


def case_a_reference(t: np.ndarray) -> Reference:
    """Case A: q1r = 57.3 deg sin(pi t), q2r = 57.3 deg cos(pi t), i.e. 1 rad amplitude."""
    w = math.pi
    s, c = np.sin(w * t), np.cos(w * t)
    return Reference(t, np.stack([s, c], axis=1), np.stack([w * c, -w * s], axis=1),
                     np.stack([-w * w * s, -w * w * c], axis=1))


CASE_B_TARGET = (0.045, 0.35)     # m, the leaf in the base plane
CASE_B_START = (0.0, 0.0)         # rad: the stretched Table 1 arm, tip at (0.509, 0)
CASE_B_DURATION = 5.0             # s, te of eq. (42) and the simulated time


def case_a(duration: float = 15.0) -> Scenario:
    return Scenario("case-a", "Case A: sinusoidal tracking", duration, case_a_reference,
                    q0=(math.radians(2.8), math.radians(2.8)))


def case_b_end_points() -> tuple[np.ndarray, np.ndarray]:
    """Start pose and the elbow-up inverse kinematics of the leaf, on the Table 1 arm."""
    goal = trajectories.elbow_up_ik(embedded("paper_arm_table1"), CASE_B_TARGET)
    return np.array(CASE_B_START), goal


def case_b(duration: float = CASE_B_DURATION) -> Scenario:
    start, goal = case_b_end_points()

    def reference(t):
        return trajectories.cycloid(t, start, goal, CASE_B_DURATION)
    return Scenario("case-b", "Case B: motion planning to the leaf", duration, reference,
                    q0=tuple(start))


def robustness(duration: float = 15.0, dropout_start: float = 5.0) -> list[Scenario]:
    """Case A under one change at a time."""
    base = case_a(duration)
    d = base.disturbances
    return [
        replace(base, key="nominal", title="nominal Case A"),
        replace(base, key="mass+30%", title="plant masses and inertias +30 %", mass_scale=1.3),
        replace(base, key="mass-30%", title="plant masses and inertias -30 %", mass_scale=0.7),
        replace(base, key="noise x5", title="torque noise x5 (0.75 N m)",
                disturbances=replace(d, torque_noise_std=5 * d.torque_noise_std)),
        replace(base, key="q noise 1e-4", title="measurement noise on q, 1e-4 rad",
                disturbances=replace(d, q_noise_std=1e-4)),
        replace(base, key="q noise 1e-3", title="measurement noise on q, 1e-3 rad",
                disturbances=replace(d, q_noise_std=1e-3)),
        replace(base, key="joint-1 limit /2", title="joint 1 actuator limit halved (1 N m; the "
                "controllers are not told)", limit_scale=(0.5, 1.0)),
        replace(base, key="dropout 50 ms", title=f"measurement dropout, 50 ms from t = {dropout_start:g} s (NaN)",
                disturbances=replace(d, dropout=(dropout_start, 0.05))),
        replace(base, key="wind", title="wind torque 0.2 N m + 0.2 N m sin(2 pi 0.5 t)",
                disturbances=replace(d, wind_constant=(0.2, 0.2), wind_amplitude=(0.2, 0.2))),
    ]
