"""The simulated studies: the paper's Case A and Case B, and the robustness variants.

Modelling choices (docs/runtime.md explains each):
* dynamics of both cases: the Section 5 arm (generated/paper_arm); Case B's kinematics
  (start pose, inverse kinematics of the leaf, workspace, Figure 19): the Table 1 arm
  (generated/paper_arm_table1);
* Case A starts at q = (2.8, 2.8) deg, dq = 0 (the paper's "(0, 0, 2.8, 2.8)");
* Case B starts at rest at the start of its planned trajectory, q = (0, 0) (the stretched
  arm, tip at (0.509, 0)), with Case A's torque noise ("the other initial conditions were
  the same as those in Case A");
* torque noise N(0, 0.15^2) N m per joint, a new draw each control period.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Callable

import numpy as np

from . import trajectories
from .disturbances import Disturbances
from .models import RobotFiles, embedded

CASE_B_TARGET = (0.045, 0.35)     # m, the leaf in the base plane
CASE_B_START = (0.0, 0.0)         # rad: the stretched Table 1 arm, tip at (0.509, 0)
CASE_B_DURATION = 5.0             # s, te of eq. (42) and the simulated time


@dataclass(frozen=True)
class Scenario:
    key: str                                   # "case-a", "case-b", "mass+30%", ...
    title: str
    duration: float                            # s
    reference: Callable                        # t (N,) -> trajectories.Reference
    q0: tuple
    dq0: tuple = (0.0, 0.0)
    disturbances: Disturbances = Disturbances()
    mass_scale: float = 1.0                    # plant masses and inertias / the controllers'
    limit_scale: tuple = (1.0, 1.0)            # plant torque limit / the robot file's
    robot: RobotFiles = field(default_factory=lambda: embedded("paper_arm"))
    note: str = ""


def case_a(duration: float = 15.0) -> Scenario:
    return Scenario("case-a", "Case A: sinusoidal tracking", duration, trajectories.case_a,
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
