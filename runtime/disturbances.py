"""Disturbance and measurement sequences, drawn once in numpy before a run so that both
backends and every controller of a study see exactly the same numbers.

Each sequence has one row per control period (ZOH): row k acts over [t_k, t_k + dt).
The seed feeds a SeedSequence with one independent stream per kind of noise, so turning
measurement noise on does not change the torque noise of the same seed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Disturbances:
    torque_noise_std: float = 0.15          # N m, Gaussian, per joint, new draw each period
    wind_constant: tuple = ()               # N m per joint (empty: none)
    wind_amplitude: tuple = ()              # N m per joint, sinusoidal part
    wind_frequency: float = 0.5             # Hz
    q_noise_std: float = 0.0                # rad, added to the measured q
    dq_noise_std: float = 0.0               # rad/s, added to the measured dq
    dropout: tuple | None = None            # (start, duration) s: measurements are NaN

    def describe(self) -> dict:
        return {"torque_noise_std_Nm": self.torque_noise_std,
                "wind_constant_Nm": list(self.wind_constant), "wind_amplitude_Nm": list(self.wind_amplitude),
                "wind_frequency_Hz": self.wind_frequency, "q_noise_std_rad": self.q_noise_std,
                "dq_noise_std_rad_s": self.dq_noise_std,
                "dropout_s": list(self.dropout) if self.dropout else None}


@dataclass(frozen=True)
class Sequences:
    torque: np.ndarray      # (N, n) external torque added to the actuator torque [N m]
    noise_q: np.ndarray     # (N, n) added to the measured q (NaN: no measurement)
    noise_dq: np.ndarray    # (N, n) added to the measured dq (NaN: no measurement)


def wind(t: np.ndarray, n: int, d: Disturbances) -> np.ndarray:
    constant = np.asarray(d.wind_constant or (0.0,) * n, dtype=float)
    amplitude = np.asarray(d.wind_amplitude or (0.0,) * n, dtype=float)
    return constant + amplitude * np.sin(2.0 * math.pi * d.wind_frequency * t)[:, None]


def draw(d: Disturbances, t: np.ndarray, n: int, seed: int) -> Sequences:
    torque_rng, q_rng, dq_rng = (np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(3))
    shape = (len(t), n)
    torque = d.torque_noise_std * torque_rng.standard_normal(shape) + wind(t, n, d)
    noise_q = d.q_noise_std * q_rng.standard_normal(shape)
    noise_dq = d.dq_noise_std * dq_rng.standard_normal(shape)
    if d.dropout:
        start, duration = d.dropout
        # half-open [start, start + duration), with a tolerance so 50 ms at 0.1 ms is 500 samples
        lost = (t >= start - 1e-12) & (t < start + duration - 1e-12)
        noise_q[lost] = np.nan
        noise_dq[lost] = np.nan
    return Sequences(torque, noise_q, noise_dq)
