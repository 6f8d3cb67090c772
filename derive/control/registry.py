"""The registry of control laws: the one list of what `derive` generates, in order.  The
generated control module carries the names and labels (``LAWS``), so the runtime, its
figures and reports read them from there and never import derive.

A new law is one module with a builder ``(chain, graph, dynamics, symbols) -> ControlLaw``
and one ``register(LawEntry(...))``."""
from __future__ import annotations

import difflib
from dataclasses import dataclass
from typing import Callable

from .bfasmc_nn import bfasmc_nn
from .computed_torque import computed_torque
from .fntsmc_leso import fntsmc_leso
from .ladrc import ladrc
from .law import ControlLaw, LawError
from .pd_gravity import pd_gravity


@dataclass(frozen=True)
class LawEntry:
    name: str                       # a C identifier; prefixes the generated functions
    label: str                      # short name for tables and figures
    build: Callable[..., ControlLaw]
    in_paper: bool = False          # one of the paper's three controllers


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


for _entry in (LawEntry("bfasmc_nn", "BFASMC-NN", bfasmc_nn, in_paper=True),
               LawEntry("fntsmc_leso", "FNTSMC-LESO", fntsmc_leso, in_paper=True),
               LawEntry("ladrc", "LADRC", ladrc, in_paper=True),
               LawEntry("computed_torque", "computed torque (not in the paper)", computed_torque),
               LawEntry("pd_gravity", "PD + gravity", pd_gravity)):
    register(_entry)
