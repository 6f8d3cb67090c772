"""Validating YAML input files field by field: robot files (derive) and study files (runtime)
share these checks, so that every bad input is one line naming the file and the field, with
the closest name for a misspelt key.  Plain Python: neither stage's maths is imported."""
from __future__ import annotations

import ast
import difflib
import math
import operator

import yaml


class Invalid(Exception):
    """A field that cannot be used: `field` is its path (``joints[1].inertia``)."""

    def __init__(self, field: str, message: str):
        super().__init__(field, message)
        self.field, self.message = field, message


def yaml_message(exc: yaml.YAMLError) -> str:
    mark, problem = getattr(exc, "problem_mark", None), getattr(exc, "problem", None)
    if mark is None or problem is None:
        return "malformed YAML: " + clip(" ".join(str(exc).split()))   # keep it to one line
    return f"malformed YAML at line {mark.line + 1}, column {mark.column + 1}: {problem}"


def join(parent: str, key: str) -> str:
    return f"{parent}.{key}" if parent else key


def clip(text: str, limit: int = 200) -> str:
    """At most `limit` characters of a value in a message (never a whole file)."""
    return text if len(text) <= limit else text[:limit] + f"... ({len(text)} characters)"


def found(value: object) -> str:
    """Describe a value the way a YAML author wrote it, for 'expected X, got Y' messages
    (at most 200 characters of it)."""
    if value is None:
        return "nothing"
    if isinstance(value, bool):
        return f"a boolean ({str(value).lower()})"
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)} item{'' if len(value) == 1 else 's'}" if value else "an empty list"
    return clip(repr(value))


# --- Numbers: literals or small expressions such as "pi/2" -------------------------------

_BINARY = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
           ast.Div: operator.truediv, ast.Pow: operator.pow}
_UNARY = {ast.UAdd: operator.pos, ast.USub: operator.neg}
_NAMES = {"pi": math.pi, "inf": math.inf}


def evaluate(node: ast.AST) -> float:
    """Evaluate a whitelisted arithmetic expression tree; anything else is a ValueError."""
    if isinstance(node, ast.Constant) and type(node.value) in (int, float):   # not bool/complex
        return float(node.value)
    if isinstance(node, ast.Name) and node.id in _NAMES:
        return _NAMES[node.id]
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
        return _UNARY[type(node.op)](evaluate(node.operand))
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        result = _BINARY[type(node.op)](evaluate(node.left), evaluate(node.right))
        if isinstance(result, complex):   # e.g. (-8)**(1/3)
            raise ArithmeticError("the result is not a real number")
        return result
    raise ValueError(node)


def number(value: object, field: str, *, finite: bool = True) -> float:
    # bool is a subclass of int, but a YAML `true` is never meant as 1.
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise Invalid(field, f"expected a number, got {found(value)}")
    try:
        x = evaluate(ast.parse(value.strip(), mode="eval").body) if isinstance(value, str) \
            else float(value)
    except (SyntaxError, ValueError, RecursionError):
        raise Invalid(field, f"expected a number, got {found(value)}") from None
    except OverflowError:
        raise Invalid(field, f"cannot evaluate {found(value)}: the result is too large") from None
    except ArithmeticError as exc:
        raise Invalid(field, f"cannot evaluate {found(value)}: {exc}") from None
    if math.isnan(x):
        raise Invalid(field, f"expected a number, got {found(value)}")
    if finite and math.isinf(x):
        raise Invalid(field, f"expected a finite number, got {found(value)}")
    return x


def nonnegative(value: object, field: str) -> float:
    x = number(value, field)
    if x < 0:
        raise Invalid(field, f"expected a number >= 0, got {x:g}")
    return x


def positive(value: object, field: str) -> float:
    x = number(value, field)
    if not x > 0:
        raise Invalid(field, f"expected a number > 0, got {x:g}")
    return x


def integer(value: object, field: str, minimum: int = 0) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise Invalid(field, f"expected a whole number, got {found(value)}")
    if value < minimum:
        raise Invalid(field, f"expected a whole number >= {minimum}, got {value}")
    return value


def vector(value: object, field: str, n: int = 3, *, finite: bool = True) -> tuple[float, ...]:
    if not isinstance(value, list) or len(value) != n:
        raise Invalid(field, f"expected a list of {n} numbers, got {found(value)}")
    return tuple(number(x, f"{field}[{i}]", finite=finite) for i, x in enumerate(value))


def per_joint(value: object, field: str, n: int, check=number) -> tuple[float, ...]:
    """A number for every joint: a list of n, or one number that applies to every joint."""
    if isinstance(value, list):
        if len(value) != n:
            raise Invalid(field, f"expected {n} numbers (one per joint) or one number, got {found(value)}")
        return tuple(check(x, f"{field}[{i}]") for i, x in enumerate(value))
    return (check(value, field),) * n


def text(value: object, field: str, choices: tuple[str, ...] | None = None) -> str:
    if not isinstance(value, str) or not value.strip():
        raise Invalid(field, f"expected a name, got {found(value)}")
    if choices is not None and value not in choices:
        close = difflib.get_close_matches(value, choices, n=1, cutoff=0.5)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise Invalid(field, f"unknown value {found(value)}{hint}; expected one of {', '.join(choices)}")
    return value


# --- Mappings -----------------------------------------------------------------------------

def mapping(value: object, field: str, allowed, required: tuple[str, ...] = ()) -> dict:
    """Check a mapping's keys against the allowed names; unknown keys are reported before
    missing ones, since a misspelt key is usually both."""
    if not isinstance(value, dict):
        raise Invalid(field, f"expected a mapping (fields: {', '.join(allowed)}), got {found(value)}")
    for key in value:
        if key not in allowed:
            raise Invalid(join(field, str(key)), unknown(str(key), allowed))
    for key in required:
        if key not in value:
            raise Invalid(join(field, key), "missing required field")
    return value


def unknown(key: str, allowed) -> str:
    close = difflib.get_close_matches(key, list(allowed), n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else f"; expected one of {', '.join(allowed)}"
    return f"unknown field {key!r}{hint}"
