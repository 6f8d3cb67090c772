"""What every expression printer shares: literals, and the printing of Min, Max, Piecewise
and booleans, which the languages only spell differently.  Each backend's printer
(:mod:`derive.codegen.c.printer`, :mod:`derive.codegen.python.printer`) prints single
expressions; the layout of a file is its templates' job."""
from __future__ import annotations


def float_literal(x) -> str:
    """Shortest decimal that round-trips the double (repr); always with a dot or exponent."""
    text = repr(float(x))
    return text if any(ch in text for ch in ".en") else text + ".0"


class BranchPrinting:
    """Min, Max, Piecewise and booleans: one logic for both languages, which differ only in
    spelling (set by each printer: fmin, fmax, true, false, ternary)."""

    def _print_Min(self, expr):
        return self._nest(self.fmin, [self._print(a) for a in expr.args])

    def _print_Max(self, expr):
        return self._nest(self.fmax, [self._print(a) for a in expr.args])

    @staticmethod
    def _nest(function: str, args: list[str]) -> str:
        text = args[-1]
        for a in reversed(args[:-1]):
            text = f"{function}({a}, {text})"
        return text

    def _print_Piecewise(self, expr):
        *cases, (last, _) = expr.args
        text = self._print(last)
        for value, condition in reversed(cases):
            text = self.ternary(self._print(condition), self._print(value), text)
        return text

    def _print_IsFinite(self, expr):
        return f"isfinite({self._print(expr.args[0])})"

    def _print_BooleanTrue(self, expr):
        return self.true

    def _print_BooleanFalse(self, expr):
        return self.false

    def integer_power(self, base, exponent: int, one: str) -> str:
        """x**k for 1 < |k| <= 4 multiplied out, in parentheses (sympy's Mul printer takes a
        Pow for a tight-binding atom, and would print x/(y*y) as x/y*y), the same in both
        languages so that both round identically."""
        b = self.parenthesize(base, 100)
        product = "*".join([b] * abs(exponent))
        return f"({product})" if exponent > 0 else f"({one}/({product}))"
