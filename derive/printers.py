"""Expression printers, one per language.  They print single expressions; the layout of a
file (signatures, temporaries, outputs) is the templates' job.

C: one source serves float and double.  Every literal goes through ``<NAME>_R(x)``, which
pastes an ``F`` suffix in float builds, and every libm call through a macro that picks
``sinf`` or ``sin``, so a float build never promotes to double (SymForce and sympy's
float32 printer do the same at generation time; CasADi's C keeps double literals).
Python: numpy ufuncs, so that every function also accepts a batch of states.
"""
from __future__ import annotations

import sympy as sp
from sympy.printing.c import C99CodePrinter
from sympy.printing.pycode import PythonCodePrinter


def float_literal(x) -> str:
    """Shortest decimal that round-trips the double (repr); always with a dot or exponent."""
    text = repr(float(x))
    return text if any(ch in text for ch in ".en") else text + ".0"


class _Branches:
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


class CPrinter(_Branches, C99CodePrinter):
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
        return expr.name

    def _print_Float(self, expr):
        return f"{self.macro}_R({float_literal(expr)})"

    def _print_Integer(self, expr):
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


class PythonPrinter(_Branches, PythonCodePrinter):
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
        return expr.name

    def _print_Float(self, expr):
        return float_literal(expr)

    def _print_Integer(self, expr):
        return float_literal(int(expr))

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

