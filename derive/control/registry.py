"""The registry of control laws: the one list of what `derive` generates, in order.  The
generated control module carries the names and labels (``LAWS``), so the runtime, its
figures and reports read them from there and never import derive.

A new law is one module with a builder ``(chain, graph, dynamics, symbols) -> ControlLaw``
and one ``register(LawEntry(...))``.

An entry may declare its tunable gains (``tunable``): the fields `tune` searches, each with
bounds and a scale.  Relative bounds are factors of the robot set's value of the field (the
defaults derive computes from the robot), absolute bounds are numbers; derive writes them, made
absolute per element, as ``TUNABLE`` in the control module (docs/tuning.md)."""
from __future__ import annotations

import difflib
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .bfasmc_nn import bfasmc_nn
from .computed_torque import computed_torque
from .fntsmc_leso import fntsmc_leso
from .ladrc import ladrc
from .law import ControlLaw, Domain, LawError
from .pd_gravity import pd_gravity


@dataclass(frozen=True)
class LawEntry:
    name: str                       # a C identifier; prefixes the generated functions
    label: str                      # short name for tables and figures
    build: Callable[..., ControlLaw]
    in_paper: bool = False          # one of the paper's three controllers
    tunable: tuple = ()             # Tunable(...) per field `tune` searches; the rest stay fixed


@dataclass(frozen=True)
class Tunable:
    """A tunable field: every element searched in [low, high] (times the robot set's value when
    relative), on a log scale for positive scales, linear for exponents and ratios."""
    field: str
    low: float
    high: float
    scale: str = "log"              # "log" | "linear"
    relative: bool = True

    def bounds(self, default) -> dict:
        """{"low", "high", "scale"} for a field whose robot-set value is `default` (a float
        or a list of floats): lists for a vector field, floats for a scalar one."""
        value = np.asarray(default, dtype=float)
        low = self.low * np.abs(value) if self.relative else np.full(value.shape, self.low)
        high = self.high * np.abs(value) if self.relative else np.full(value.shape, self.high)
        if not (np.all(np.isfinite(low)) and np.all(low < high) and (self.scale == "linear" or np.all(low > 0))):
            raise LawError(f"tunable {self.field}: bounds [{low}, {high}] are not a valid {self.scale} range")
        as_out = (lambda a: float(a)) if value.ndim == 0 else (lambda a: [float(x) for x in a])
        return {"low": as_out(low), "high": as_out(high), "scale": self.scale}


def tunable_bounds(entries, robot_set: dict, domains: dict | None = None) -> dict:
    """TUNABLE of a control module: law -> field -> {"low", "high", "scale"}, from each entry's
    declaration and the robot set (GAIN_SETS["robot"]) of this robot.  domains: DOMAINS of the
    module (law -> field -> Domain.as_dict()); a search box that leaves a field's domain fails."""
    out = {}
    for entry in (e for e in entries if e.tunable):
        values = robot_set[entry.name]
        unknown = [t.field for t in entry.tunable if t.field not in values]
        if unknown:
            raise LawError(f"law {entry.name!r}: tunable field {unknown[0]!r} is not one of its gains")
        out[entry.name] = {t.field: t.bounds(values[t.field]) for t in entry.tunable}
        for name, bounds in out[entry.name].items():
            if (declared := (domains or {}).get(entry.name, {}).get(name)) is None:
                continue
            domain = Domain.from_dict(declared)
            if domain.first_outside(np.ravel([bounds["low"], bounds["high"]])) is not None:
                raise LawError(f"law {entry.name!r}: the search box of {name!r} leaves its domain "
                               f"({domain.describe()})")
    return out


def _log(field, low=0.1, high=10.0):
    return Tunable(field, low, high, "log", relative=True)


def _linear(field, low, high):
    return Tunable(field, low, high, "linear", relative=False)


# The search spaces (docs/tuning.md): scales in log space over two decades around the robot
# set (one around the input gains, the model's), exponents linear within the laws' own
# admissible ranges.  Structural choices stay fixed: BFASMC-NN's RBF layout (centres, width,
# input scale), psi_mode and every flag, the optional k_s term (off, not in the paper).
TUNABLE = {
    "bfasmc_nn": (_log("lam"), _linear("gam", 1.1, 1.9), _log("delta_m", 0.3, 3.0), _log("delta"),
                  _log("alpha"), _log("L"), _log("eps", 0.2, 5.0), _log("eta"), _log("w_max")),
    "fntsmc_leso": (_log("beta1"), _linear("gamma1", 1.1, 1.9), _log("k1"), _log("k2"),
                    _linear("rho", 0.2, 0.9), _log("b0", 0.3, 3.0), _log("wo")),
    "ladrc": (_log("wo"), _log("wc"), _log("b0", 0.3, 3.0)),
    "computed_torque": (_log("wn"), _linear("zeta", 0.3, 3.0)),
    "pd_gravity": (_log("kp"), _log("kd")),
}


_LAWS: dict[str, LawEntry] = {}


def register(entry: LawEntry) -> LawEntry:
    if not entry.name.isidentifier():
        raise LawError(f"law {entry.name!r}: the name is not an identifier")
    if entry.name in _LAWS and _LAWS[entry.name] != entry:
        raise LawError(f"law {entry.name!r} is registered already")
    _LAWS[entry.name] = entry
    return entry


def unregister(name: str) -> None:
    _LAWS.pop(name, None)


def laws() -> list[LawEntry]:
    return list(_LAWS.values())


def get(name: str) -> LawEntry:
    if name not in _LAWS:
        close = difflib.get_close_matches(name, _LAWS, n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise LawError(f"unknown controller {name!r}{hint}; known: {', '.join(_LAWS)}")
    return _LAWS[name]


for _entry in (LawEntry("bfasmc_nn", "BFASMC-NN", bfasmc_nn, in_paper=True, tunable=TUNABLE["bfasmc_nn"]),
               LawEntry("fntsmc_leso", "FNTSMC-LESO", fntsmc_leso, in_paper=True, tunable=TUNABLE["fntsmc_leso"]),
               LawEntry("ladrc", "LADRC", ladrc, in_paper=True, tunable=TUNABLE["ladrc"]),
               LawEntry("computed_torque", "computed torque (not in the paper)", computed_torque,
                        tunable=TUNABLE["computed_torque"]),
               LawEntry("pd_gravity", "PD + gravity", pd_gravity, tunable=TUNABLE["pd_gravity"])):
    register(_entry)
