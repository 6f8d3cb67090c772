"""The Python expression printer: scalar maths on plain floats through the math module."""
from __future__ import annotations

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

from ..printing import BranchPrinting, float_literal


class PythonPrinter(BranchPrinting, PythonCodePrinter):
    """Scalar maths on plain floats through the math module (several times faster per call
    than numpy ufuncs on scalars); sign, fmin and fmax through helpers of the generated module
    that behave as the C (sign(0) = 0, fmin/fmax ignore a NaN)."""
    RENAME = {"Abs": "abs", "sign": "_sign", "IsFinite": "isfinite"}
    SAFE = {"sin": "_sin", "cos": "_cos", "tan": "_tan"}

    def __init__(self, safe_trig: bool = False):
        """safe_trig: sin/cos/tan through helpers that return NaN for an infinite argument
        (math.sin raises), so that a controller's non-finite fallback is reached as in C."""
        super().__init__({"strict": False})
        self.safe_trig = safe_trig
        self.rename = {**self.RENAME, **(self.SAFE if safe_trig else {})}
        self.fmin, self.fmax, self.true, self.false = "_fmin", "_fmax", "True", "False"

    # A helper's body is written inline where its arguments are plain names or numbers (or
    # their negations), which cost nothing to evaluate twice: a Python call costs more than
    # the comparison it makes.  The values are those of the helpers, bit for bit.

    @staticmethod
    def _plain(expr) -> bool:
        return expr.is_Symbol or expr.is_Number or (expr.is_Mul and len(expr.args) == 2
                                                    and expr.args[0] == -1 and expr.args[1].is_Symbol)

    @staticmethod
    def _finite(text: str) -> str:
        # x - x is 0.0 for a finite x and NaN for an infinite or NaN one: one subtraction and
        # one comparison, against two comparisons and a negation of -inf < x < inf
        return f"{text} - {text} == 0.0"

    def _print_sign(self, expr):
        if not self._plain(expr.args[0]):
            return self._print_Function(expr)
        x = self._print(expr.args[0])
        return f"(1.0 if {x} > 0.0 else (-1.0 if {x} < 0.0 else 0.0))"

    def _print_trig(self, expr):
        name = type(expr).__name__
        if not (self.safe_trig and self._plain(expr.args[0])):
            return self._print_Function(expr)
        x = self._print(expr.args[0])
        return f"({name}({x}) if {self._finite(x)} else _NAN)"

    def _print_IsFinite(self, expr):
        if not (self.safe_trig and self._plain(expr.args[0])):
            return super()._print_IsFinite(expr)
        return f"({self._finite(self._print(expr.args[0]))})"

    conjunction = "and"

    @staticmethod
    def finite_sum(total: str) -> str:
        return f"({total} == 0.0)"

    def sums_finite(self, finite: list) -> bool:
        return self.safe_trig and all(self._plain(a.args[0]) for a in finite)

    def _print_Min(self, expr):
        return self._inline_extremum(expr, "<") or super()._print_Min(expr)

    def _print_Max(self, expr):
        return self._inline_extremum(expr, ">") or super()._print_Max(expr)

    def _inline_extremum(self, expr, better: str) -> str | None:
        """C99 fmin(a, b) / fmax(a, b) of two plain arguments (a NaN one is ignored)."""
        if len(expr.args) != 2 or not all(self._plain(a) for a in expr.args):
            return None
        a, b = (self._print(x) for x in expr.args)
        return f"({b} if ({a} != {a} or {b} {better} {a}) else {a})"

    @staticmethod
    def ternary(condition, value, otherwise):
        return f"({value} if {condition} else {otherwise})"

    def _print_Symbol(self, expr):
        return self.print_symbol(expr)

    @staticmethod
    def cast_to_real(text: str) -> str:
        return text     # Python converts an int exactly where it meets a float (|x| < 2^53)

    def _print_Float(self, expr):
        return float_literal(expr)

    def _print_Integer(self, expr):
        return str(int(expr)) if self.integer_context else float_literal(int(expr))

    def _print_Rational(self, expr):
        return float_literal(expr.p / expr.q)

    def _print_Function(self, expr):
        name = type(expr).__name__
        name = self.rename.get(name, name)
        return f"{name}({', '.join(self._print(a) for a in expr.args)})"

    _print_sin = _print_cos = _print_tan = _print_trig
    _print_asin = _print_acos = _print_Function
    _print_atan = _print_atan2 = _print_exp = _print_log = _print_tanh = _print_Function
    _print_Abs = _print_Function

    def _print_Pow(self, expr):
        base, exponent = expr.args
        if exponent == sp.Rational(1, 2):
            return f"sqrt({self._print(base)})"
        if exponent == -1:
            return f"(1.0/{self.parenthesize(base, 100)})"
        if exponent.is_Integer and 1 < abs(exponent) <= 4:
            return self.integer_power(base, int(exponent), "1.0")
        if exponent.is_Integer:
            power = str(int(exponent))
        else:
            power = self._print(exponent)
            power = power if exponent.is_Atom else f"({power})"
        return f"{self.parenthesize(base, 100)}**{power}"
