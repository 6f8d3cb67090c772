"""Symbolic building blocks: an expression graph with named intermediates, 3-vector algebra,
and numbers as exact sympy values.

Derivations stay compact because every non-trivial entry of every vector or matrix is bound
to a fresh symbol as soon as it is computed (common subexpressions are shared by
construction, as in SymPyBotics).  The expressions of a derivation therefore never grow: they
are short sums of products of earlier symbols.  :mod:`derive.codegen.program` later keeps what a
function needs and runs one CSE over it.
"""
from __future__ import annotations

import math

import sympy as sp

from ..canonical import could_extract_minus_sign, minus, negated, plus, times


class Graph:
    """An ordered list of definitions ``symbol = expression`` built during a derivation.

    ``let`` returns a symbol for any expression worth naming, reusing the symbol of an
    identical expression defined before (hash-consing).
    """

    def __init__(self, prefix: str = "x"):
        self.prefix = prefix
        self.definitions: dict[sp.Symbol, sp.Expr] = {}
        self._by_expression: dict[sp.Expr, sp.Symbol] = {}

    def let(self, expr) -> sp.Expr:
        expr = sp.sympify(expr)
        if _is_trivial(expr):
            return expr
        known = self._by_expression.get(expr)
        if known is not None:
            return known
        if could_extract_minus_sign(expr):
            return -self.let(negated(expr))
        symbol = sp.Symbol(f"{self.prefix}{len(self.definitions)}", real=True)
        self.definitions[symbol] = expr
        self._by_expression[expr] = symbol
        return symbol

    def copy(self) -> Graph:
        """A graph with these definitions that grows apart from this one: what each adds is
        numbered from the same count, as if it alone had been built on this one."""
        graph = Graph(self.prefix)
        graph.definitions = dict(self.definitions)
        graph._by_expression = dict(self._by_expression)
        return graph

    def vec(self, entries) -> list:
        return [self.let(e) for e in entries]

    def mat(self, rows) -> list:
        return [[self.let(e) for e in row] for row in rows]

    def expand(self, expr) -> sp.Expr:
        """Substitute every intermediate back (for small test oracles only)."""
        expr = sp.sympify(expr)
        for _ in range(len(self.definitions) + 1):
            names = [s for s in expr.free_symbols if s in self.definitions]
            if not names:
                return expr
            expr = expr.xreplace({s: self.definitions[s] for s in names})
        raise RuntimeError("cyclic definitions")


def _is_trivial(expr: sp.Expr) -> bool:
    if expr.is_Atom:
        return True
    # -x costs nothing once printed inside a sum; naming it would only add a line.
    return expr.is_Mul and len(expr.args) == 2 and expr.args[0] == -1 and expr.args[1].is_Atom


# ---- 3-vector algebra on lists of sympy expressions -------------------------------------

# (times, plus and minus are a * b, a + b and a - b, faster on numbers and symbols)

def cross(a, b):
    return [minus(times(a[1], b[2]), times(a[2], b[1])), minus(times(a[2], b[0]), times(a[0], b[2])),
            minus(times(a[0], b[1]), times(a[1], b[0]))]


def dot(a, b):
    total = sp.S.Zero
    for x, y in zip(a, b):
        total = plus(total, times(x, y))
    return total


def add(a, b):
    return [plus(x, y) for x, y in zip(a, b)]


def sub(a, b):
    return [minus(x, y) for x, y in zip(a, b)]


def scale(k, a):
    return [times(k, x) for x in a]


def matvec(m, v):
    return [dot(row, v) for row in m]


def matTvec(m, v):
    """m^T v."""
    return [dot([m[0][j], m[1][j], m[2][j]], v) for j in range(3)]


def matmul(a, b):
    return [[dot(a[i], [b[0][j], b[1][j], b[2][j]]) for j in range(3)] for i in range(3)]


def transpose(m):
    return [[m[j][i] for j in range(3)] for i in range(3)]


def skew(v):
    return [[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]]


def matadd(a, b):
    return [[plus(a[i][j], b[i][j]) for j in range(3)] for i in range(3)]


# ---- parameters as sympy values -----------------------------------------------------------

def number(x) -> sp.Expr:
    """A float as an exact sympy number: integers stay integers so that 0 and 1 vanish."""
    if isinstance(x, sp.Basic):
        return x
    x = float(x)
    if x == int(x) and abs(x) < 2**53:
        return sp.Integer(int(x))
    return sp.Float(x, 17)


def sin_cos(angle) -> tuple[sp.Expr, sp.Expr]:
    """sin and cos of a constant angle; numeric values within 1e-12 of 0 or +-1 are snapped
    (a twist of "pi/2" must give exactly cos = 0 so that whole terms vanish)."""
    if isinstance(angle, sp.Basic) and not angle.is_Number:
        return sp.sin(angle), sp.cos(angle)
    a = float(angle)
    return snap(math.sin(a)), snap(math.cos(a))


def snap(x: float, tolerance: float = 1e-12) -> sp.Expr:
    """A float as an exact number, snapped to 0 or +-1 within the tolerance."""
    for exact in (0.0, 1.0, -1.0):
        if abs(x - exact) < tolerance:
            return sp.Integer(int(exact))
    return sp.Float(x, 17)
