"""The generated flight controller (<robot>_flight_control.py) as the coupled loop uses it:
parameters with a study's overrides, one step from the platform's state to the body wrench
(through the rotors' allocation matrix when the platform has rotors)."""
from __future__ import annotations

import numpy as np

from ..plan import apply_overrides

ZERO3 = np.zeros(3)


class FlightController:
    def __init__(self, module, overrides: dict | None = None, allocation: np.ndarray | None = None):
        """module: the generated flight module; allocation: thrusts -> body wrench (6 x r), the
        aerial model's allocation_matrix() (None: the controller's output is the wrench)."""
        self.module = module     # overrides: the arm laws' rule, already checked by the plan
        self.params = apply_overrides(module.flight_init(), overrides or {}, "platform.flight_gains",
                                      lambda where, message: ValueError(f"{where}: {message}"), fixed=(),
                                      domains=getattr(module, "FLIGHT_DOMAINS", {}))
        self.allocation = allocation
        self.has_rotors = "max_thrust" in self.params
        self.outputs = len(self.params["max_thrust"]) if self.has_rotors else 6
        self.state = None

    def reset(self, params: dict | None = None) -> None:
        self.state = self.module.flight_reset(params or self.params)

    def command(self, t: float, q, v, hover, yaw: float):
        """(body wrench (6), the controller's output: thrusts (r) or the wrench) at the
        platform's state (q, v) for a hover set-point."""
        self.state, out = self.module.flight_step(self.params, self.state, q[:3], q[3:7], v[:3], v[3:6],
                                                  hover, ZERO3, ZERO3, yaw)
        out = np.asarray(out, dtype=float)
        return (self.allocation @ out if self.has_rotors else out), out

