"""The C expression printer.  One source serves float and double: every literal goes
through ``<NAME>_R(x)``, which pastes an ``F`` suffix in float builds, and every libm call
through a macro that picks ``sinf`` or ``sin``, so a float build never promotes to double
(SymForce and sympy's float32 printer do the same at generation time; CasADi's C keeps
double literals)."""
from __future__ import annotations

import sympy as sp
from sympy.printing.c import C99CodePrinter

from ..printing import BranchPrinting, float_literal


class CPrinter(BranchPrinting, C99CodePrinter):
    FUNCTIONS = {"sin": "SIN", "cos": "COS", "tan": "TAN", "asin": "ASIN", "acos": "ACOS",
                 "atan": "ATAN", "atan2": "ATAN2", "sqrt": "SQRT", "exp": "EXP", "log": "LOG",
                 "tanh": "TANH", "Abs": "FABS"}

    def __init__(self, prefix: str):
        super().__init__({"strict": False})
        self.macro = prefix.upper()
        self.helper = prefix
        self.fmin, self.fmax = f"{self.macro}_FMIN", f"{self.macro}_FMAX"
        self.true, self.false = "1", "0"

    @staticmethod
    def ternary(condition, value, otherwise):
        return f"(({condition}) ? {value} : {otherwise})"

    def _print_Symbol(self, expr):
        return self.print_symbol(expr)

    def cast_to_real(self, text: str) -> str:
        return f"(({self.helper}_real){text})"

    def _print_Float(self, expr):
        return f"{self.macro}_R({float_literal(expr)})"

    def _print_Integer(self, expr):
        if self.integer_context:
            return str(int(expr))
        return f"{self.macro}_R({float_literal(int(expr))})"

    def _print_Rational(self, expr):
        return f"{self.macro}_R({float_literal(expr.p / expr.q)})"

    def _print_Function(self, expr):
        name = type(expr).__name__
        if name in self.FUNCTIONS:
            args = ", ".join(self._print(a) for a in expr.args)
            return f"{self.macro}_{self.FUNCTIONS[name]}({args})"
        return super()._print_Function(expr)

    _print_sin = _print_cos = _print_tan = _print_asin = _print_acos = _print_Function
    _print_atan = _print_atan2 = _print_exp = _print_log = _print_tanh = _print_Function
    _print_Abs = _print_Function

    conjunction = "&&"

    @staticmethod
    def finite_sum(total: str) -> str:
        return f"isfinite({total})"

    def _print_sign(self, expr):
        return f"{self.helper}_sign({self._print(expr.args[0])})"

    def _print_Pow(self, expr):
        base, exponent = expr.args
        if exponent == sp.Rational(1, 2):
            return f"{self.macro}_SQRT({self._print(base)})"
        if exponent.is_Integer and 1 < abs(exponent) <= 4:
            return self.integer_power(base, int(exponent), f"{self.macro}_R(1.0)")
        if exponent == -1:
            return f"({self.macro}_R(1.0)/{self.parenthesize(base, 100)})"
        return f"{self.macro}_POW({self._print(base)}, {self._print(exponent)})"
