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
        self.rename = {**self.RENAME, **(self.SAFE if safe_trig else {})}
        self.fmin, self.fmax, self.true, self.false = "_fmin", "_fmax", "True", "False"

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

    _print_sin = _print_cos = _print_tan = _print_asin = _print_acos = _print_Function
    _print_atan = _print_atan2 = _print_exp = _print_log = _print_tanh = _print_Function
    _print_sign = _print_Abs = _print_Function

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
