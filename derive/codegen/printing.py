"""What every expression printer shares: literals, and the printing of Min, Max, Piecewise
and booleans, which the languages only spell differently.  Each backend's printer
(:mod:`derive.codegen.c.printer`, :mod:`derive.codegen.python.printer`) prints single
expressions; the layout of a file is its templates' job."""
from __future__ import annotations

from contextlib import contextmanager
from functools import cached_property, lru_cache

import sympy as sp
from sympy.core.function import AppliedUndef, UndefinedFunction
from sympy.core.mul import _keep_coeff
from sympy.printing.precedence import PRECEDENCE
from sympy.printing.precedence import precedence as sympy_precedence

from ..canonical import number_then_symbols, ordered_terms, precedence


def float_literal(x) -> str:
    """Shortest decimal that round-trips the double (repr); always with a dot or exponent."""
    text = repr(float(x))
    return text if any(ch in text for ch in ".en") else text + ".0"


def is_integer_valued(expr, int_symbols) -> bool:
    """An expression of integers only: integer literals, the symbols of int_symbols (integer
    state fields, integer temporaries), sums, products, Min, Max and Piecewise values of
    them (the conditions may be anything).  Printed in integer arithmetic."""
    expr = sp.sympify(expr)
    if expr.is_Integer:
        return True
    if expr.is_Symbol:
        return expr in int_symbols
    if isinstance(expr, sp.Piecewise):
        return all(is_integer_valued(value, int_symbols) for value, _ in expr.args)
    if isinstance(expr, (sp.Add, sp.Mul, sp.Min, sp.Max)):
        return all(is_integer_valued(a, int_symbols) for a in expr.args)
    return False


def integer_temporaries(inputs, temporaries) -> set:
    """The integer symbols of a function: its integer input fields' symbols and the
    temporaries whose expressions are integer-valued (in order, so chains propagate)."""
    ints = {s for arg in inputs for f in (arg.fields or (arg,)) if f.kind == "int" for s in f.symbols}
    for symbol, expr in temporaries:
        if not isinstance(expr, sp.logic.boolalg.Boolean) and is_integer_valued(expr, ints):
            ints.add(symbol)
    return ints


@lru_cache(maxsize=1 << 16)
def _mul_parts(expr) -> tuple:
    """What sympy's CodePrinter._print_Mul (sympy 1.14) finds in a product before it prints
    anything: the sign, the numerator's and the denominator's factors in print order, and the
    denominator factors it parenthesises (a power -1 of a product).  None of it depends on the
    language, and finding it (the factors' sort keys, the product rebuilt without its sign,
    the denominators' powers) costs more than printing them: computed once for the C and the
    Python printer.  tests/test_canonical.py compares the printed code with sympy's."""
    c, e = expr.as_coeff_Mul()
    sign = ""
    if c.is_extended_negative:      # c < 0, without sympifying the 0
        expr, sign = _kept_coefficient(-c, e), "-"
    numerator, denominator, pow_paren = [], [], []
    for item in _ordered_factors(expr):
        if item.is_commutative and item.is_Pow and item.exp.is_Rational and item.exp.is_negative:
            if item.exp != -1:
                denominator.append(sp.Pow(item.base, -item.exp, evaluate=False))
            else:
                if len(item.args[0].args) != 1 and isinstance(item.base, sp.Mul):
                    pow_paren.append(item)
                denominator.append(sp.Pow(item.base, -item.exp))
        else:
            numerator.append(item)
    parenthesised = tuple(denominator.index(item.base) for item in pow_paren if item.base in denominator)
    return sign, tuple(numerator or [sp.S.One]), tuple(denominator), parenthesised


def _kept_coefficient(c, e):
    """sympy's _keep_coeff(c, e) for a positive number c: c*e without Mul's evaluation where
    it could only put c first (e a symbol, a function, a power of a non-number)."""
    if c is not sp.S.One and e.is_commutative and (e.is_Symbol or e.is_Function or e.is_Pow and not e.base.is_number):
        return sp.Mul._from_args((c, e), is_commutative=True)
    return _keep_coeff(c, e)


def _ordered_factors(expr) -> list:
    """expr.as_ordered_factors() (by sort key), without sort keys for a product of a number
    and plain symbols."""
    plain = number_then_symbols(expr.args) if expr.is_Mul and expr.is_commutative else None
    return plain if plain is not None else expr.as_ordered_factors()


# sympy's weight for a unary minus: between a product's and a power's
_UNARY_MINUS = 0.5 * (PRECEDENCE["Pow"] + PRECEDENCE["Mul"])


def _one_plain_line(text: str) -> bool:
    """A line that the code printers' formatting leaves as it is (the C printer's
    indentation moves lines that start or end with a bracket)."""
    return text.splitlines() == [text] and not text.startswith((" ", "\t", "}", ")")) and not text.endswith(("{", "("))


class BranchPrinting:
    """Min, Max, Piecewise and booleans: one logic for both languages, which differ only in
    spelling (set by each printer: fmin, fmax, true, false, ternary).

    Integers: ``int_symbols`` are the function's integer symbols.  In the integer context
    (an integer-valued expression, see :func:`doprint_integer`) literals print as integers;
    in the real context an integer symbol is converted explicitly (``cast_to_real``), and a
    comparison of two integer-valued sides is printed in integers.

    Sums, products and doprint itself are sympy's, with their fixed costs cut (below)."""
    int_symbols: set = frozenset()
    integer_context = False

    @contextmanager
    def _number_context(self, integer: bool):
        saved, self.integer_context = self.integer_context, integer
        try:
            yield
        finally:
            self.integer_context = saved

    def doprint_integer(self, expr) -> str:
        with self._number_context(True):
            return self.doprint(expr)

    def doprint_real(self, expr) -> str:
        with self._number_context(False):
            return self.doprint(expr)

    def _as_ordered_terms(self, expr, order=None):
        # Ordering a sum's terms (sympy's default order) costs more than the rest of its
        # printing, and the C and the Python printers print the same sums: once each.
        if (order or self.order) is None:
            return list(ordered_terms(expr))
        return super()._as_ordered_terms(expr, order)

    def parenthesize(self, item, level, strict=False):
        # sympy's, with the precedence memoised: that of a product asks whether it could
        # extract a minus sign, which builds its negation
        p = precedence(item) if isinstance(item, sp.Basic) else sympy_precedence(item)
        return f"({self._print(item)})" if p < level or (not strict and p <= level) else self._print(item)

    def _print(self, expr, **kwargs):
        # sympy's Printer._print finds the method for each expression again (the printmethod
        # test's failed attribute lookup, then the _print_<class> names along the MRO): found
        # once per type of expression here, by sympy's own search (_method_of)
        if kwargs or isinstance(expr, type):
            return super()._print(expr, **kwargs)
        kind = type(expr)
        method = self._methods.get(kind)
        if method is None:
            method = self._methods[kind] = self._method_of(kind)
        if method is False:
            return super()._print(expr)
        self._print_level += 1
        try:
            return method(expr)
        finally:
            self._print_level -= 1

    @cached_property
    def _methods(self) -> dict:
        """type -> the method _print uses for it (False: sympy's _print), this printer's."""
        return {}

    def _method_of(self, kind):
        """The printing method sympy's Printer._print (sympy 1.14) picks for an expression of
        type kind, or False where it would let the expression print itself or fall back to
        emptyPrinter (those go through sympy's _print)."""
        if self.printmethod and hasattr(kind, self.printmethod):
            return False
        classes = kind.__mro__
        if AppliedUndef in classes:
            classes = classes[classes.index(AppliedUndef):]
        if UndefinedFunction in classes:
            classes = classes[classes.index(UndefinedFunction):]
        if sp.Function in classes:
            i = classes.index(sp.Function)
            classes = tuple(c for c in classes[:i] if c.__name__ == classes[0].__name__
                            or c.__name__.endswith("Base")) + classes[i:]
        for cls in classes:
            method = getattr(self, "_print_" + cls.__name__, None)
            if method is not None:
                return method
        return False

    def _handle_UnevaluatedExpr(self, expr):
        return expr     # no UnevaluatedExpr in derived code: skip sympy's walk looking for one

    # ---- sympy's printing of one expression, sums and products, with their fixed costs cut:
    # the same text (tests/test_canonical.py compares the files derive writes for three robots)

    def doprint(self, expr, assign_to=None):
        """CodePrinter.doprint of one expression: what it returns when nothing in the
        expression is unsupported and no number constant needs declaring, without the set-up
        and the formatting it does per call (a tenth of the printing time); anything else
        goes through sympy's."""
        if assign_to is None and isinstance(expr, sp.Basic):
            self._not_supported, self._number_symbols = set(), set()
            text = self._print(expr)
            if not (self._not_supported or self._number_symbols) and _one_plain_line(text):
                return text
        return super().doprint(expr, assign_to)

    def _print_Add(self, expr, order=None):
        # StrPrinter._print_Add with the precedences memoised (a product's builds its negation)
        terms = self._as_ordered_terms(expr, order=order)
        level, parts = precedence(expr), []
        for term in terms:
            text = self._print(term)
            sign = "+"
            if text.startswith("-") and not term.is_Add:
                sign, text = "-", text[1:]
            parts += [sign, f"({text})" if precedence(term) < level or term.is_Add else text]
        sign = parts.pop(0)
        return ("" if sign == "+" else sign) + " ".join(parts)

    def _print_Mul(self, expr):
        # CodePrinter._print_Mul with the analysis of the product shared by both languages
        if self.order is not None or expr in getattr(self, "math_macros", ()):
            return super()._print_Mul(expr)
        sign, numerator, denominator, parenthesised = _mul_parts(expr)
        level = precedence(expr)
        if len(numerator) == 1 and sign == "-":
            a = [self.parenthesize(numerator[0], _UNARY_MINUS)]
        else:
            a = [self.parenthesize(x, level) for x in numerator]
        b = [self.parenthesize(x, level) for x in denominator]
        for k in parenthesised:
            b[k] = f"({b[k]})"
        if not b:
            return sign + "*".join(a)
        if len(b) == 1:
            return sign + "*".join(a) + "/" + b[0]
        return sign + "*".join(a) + f"/({'*'.join(b)})"

    def _print_Relational(self, expr):
        integer = (is_integer_valued(expr.lhs, self.int_symbols)
                   and is_integer_valued(expr.rhs, self.int_symbols))
        with self._number_context(integer):
            return super()._print_Relational(expr)

    def print_symbol(self, expr) -> str:
        if expr in self.int_symbols and not self.integer_context:
            return self.cast_to_real(expr.name)
        return expr.name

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
            with self._number_context(False):     # a condition is a boolean of its own
                printed_condition = self._print(condition)
            text = self.ternary(printed_condition, self._print(value), text)
        return text

    def _print_IsFinite(self, expr):
        return f"isfinite({self._print(expr.args[0])})"

    def _print_And(self, expr):
        """The IsFinite terms of a conjunction (the controllers' non-finite guard) as one
        test: x - x is 0 for a finite x and NaN for an infinite or NaN one, and one NaN term
        makes the sum NaN (a sum of zeros and NaNs cannot overflow), so the sum is finite
        exactly when every x is.  Each printer spells the test (finite_sum) and the
        conjunction: in C two instructions an input on a Cortex-M4 instead of a compare and
        a branch each, in CPython a third of the time of a comparison chain per input."""
        finite = [a for a in expr.args if type(a).__name__ == "IsFinite"]
        if len(finite) < 2 or not self.sums_finite(finite):
            return super()._print_And(expr)
        total = " + ".join(f"({v} - {v})" for v in (self._print(a.args[0]) for a in finite))
        rest = [self.parenthesize(a, sympy_precedence(expr)) for a in expr.args if a not in finite]
        return f" {self.conjunction} ".join([self.finite_sum(total), *rest])

    def sums_finite(self, finite: list) -> bool:
        """Whether these IsFinite terms are printed as one finite_sum (C: always)."""
        return True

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
