"""The search space of one law: its TUNABLE fields (from the generated control module), every
element mapped onto [0, 1] (log or linear), and back onto a full parameter dict."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Dimension:
    field: str
    index: int | None          # element of a vector field (None: a scalar field)
    low: float
    high: float
    scale: str                 # "log" | "linear"

    @property
    def name(self) -> str:
        return self.field if self.index is None else f"{self.field}[{self.index}]"

    def to_unit(self, value: float) -> float:
        if self.scale == "log":
            u = (math.log(value) - math.log(self.low)) / (math.log(self.high) - math.log(self.low))
        else:
            u = (value - self.low) / (self.high - self.low)
        return min(1.0, max(0.0, u))

    def from_unit(self, u: float) -> float:
        u = min(1.0, max(0.0, float(u)))
        if self.scale == "log":
            return math.exp(math.log(self.low) + u * (math.log(self.high) - math.log(self.low)))
        return self.low + u * (self.high - self.low)


class SpaceError(ValueError):
    """A TUNABLE declaration that cannot be searched (names the law and the field)."""


@dataclass(frozen=True)
class SearchSpace:
    law: str
    dimensions: tuple
    defaults: dict             # the full parameter dict the decoded gains go into

    @property
    def size(self) -> int:
        return len(self.dimensions)

    def encode(self, params: dict) -> np.ndarray:
        """Gains -> unit coordinates (a value outside its bounds is clipped onto them)."""
        return np.array([d.to_unit(_element(params[d.field], d.index)) for d in self.dimensions])

    def decode(self, unit) -> dict:
        """Unit coordinates -> the full parameter dict (the tuned fields replaced)."""
        params = {k: (np.array(v, dtype=float) if isinstance(v, np.ndarray) else v) for k, v in self.defaults.items()}
        for d, u in zip(self.dimensions, np.asarray(unit, dtype=float)):
            if d.index is None:
                params[d.field] = d.from_unit(u)
            else:
                params[d.field] = np.array(params[d.field], dtype=float)
                params[d.field].reshape(-1)[d.index] = d.from_unit(u)
        return params

    def gains(self, unit) -> dict:
        """Only the tuned fields, as plain floats / lists (a gains file's `law: {field: value}`)."""
        params = self.decode(unit)
        out = {}
        for d in self.dimensions:
            value = params[d.field]
            out[d.field] = float(value) if np.ndim(value) == 0 else [float(x) for x in np.ravel(value)]
        return out


def _element(value, index):
    return float(value) if index is None else float(np.ravel(value)[index])


def search_space(law: str, tunable: dict, defaults: dict) -> SearchSpace:
    """tunable: TUNABLE[law] of the control module; defaults: the law's parameter dict."""
    dims = []
    for name, spec in tunable.items():
        if name not in defaults:
            raise SpaceError(f"{law}.{name}: a tunable field the controller does not have")
        scale = spec.get("scale")
        if scale not in ("log", "linear"):
            raise SpaceError(f"{law}.{name}: scale must be log or linear, got {scale!r}")
        lows, highs = np.ravel(spec["low"]).astype(float), np.ravel(spec["high"]).astype(float)
        size = int(np.size(defaults[name]))
        if lows.size != size or highs.size != size:
            raise SpaceError(f"{law}.{name}: bounds for {lows.size} elements, the field has {size}")
        for i, (lo, hi) in enumerate(zip(lows, highs)):
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi and (scale == "linear" or lo > 0)):
                raise SpaceError(f"{law}.{name}: bounds [{lo}, {hi}] are not a {scale} range")
            dims.append(Dimension(name, None if np.ndim(defaults[name]) == 0 else i, float(lo), float(hi), scale))
    if not dims:
        raise SpaceError(f"{law}: no tunable gains declared")
    return SearchSpace(law, tuple(dims), dict(defaults))
