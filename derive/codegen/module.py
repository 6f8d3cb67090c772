"""What a backend renders: one generated module (the model or the controllers of a robot)
as lowered Programs, plus what every language describes alike (argument shapes, wrapped
docstrings)."""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .program import Program, free_symbols


@dataclass(frozen=True)
class Module:
    robot: str                   # the robot's name, prefix of every generated symbol
    kind: str                    # "model", "control", "aerial_model": <robot>_<kind>.<suffix>
    doc: str
    programs: tuple[Program, ...]
    dof: int
    laws: tuple = ()             # control modules: (name, label, title, in_paper) per law
    constants: tuple = ()        # (name, value): plain data (dicts, lists, floats) for the Python module
    symbol_prefix: str = ""      # C functions and macros: <symbol_prefix>_f (default the robot's name)

    @property
    def base(self) -> str:
        return f"{self.robot}_{self.kind}"

    @property
    def prefix(self) -> str:
        """What the C names of this module's functions and macros start with.  The real type
        <robot>_real and <ROBOT>_USE_FLOAT stay the robot's: one precision per robot."""
        return self.symbol_prefix or self.robot


def describe(arg) -> dict:
    shape = "scalar" if arg.shape == () and not arg.fields else (
        f"struct {arg.struct}" if arg.fields else "x".join(map(str, arg.shape)))
    return {"name": arg.name, "size": arg.size, "doc": arg.doc, "shape": shape,
            "py_shape": "dict" if arg.fields else ("float" if arg.shape == () else f"array {arg.shape}")}


def wrap(text: str, width: int = 88) -> list[str]:
    words, lines, line = text.split(), [], ""
    for w in words:
        if line and len(line) + 1 + len(w) > width:
            lines.append(line)
            line = w
        else:
            line = f"{line} {w}" if line else w
    return lines + ([line] if line else [])


def free_names(program: Program) -> set[str]:
    return {s.name for expr in program.expressions() for s in free_symbols(expr)}


def uses(programs, kind) -> bool:
    return any(e.has(kind) for p in programs for e in p.expressions())


def has_state(programs) -> bool:
    """Stateful controllers take struct arguments; the model does not."""
    return any(arg.fields for p in programs for arg in p.spec.inputs)


def flat(exprs) -> list:
    return [sp.sympify(e) for e in exprs]
