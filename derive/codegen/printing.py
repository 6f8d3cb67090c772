"""What every expression printer shares: literals, and the printing of Min, Max, Piecewise
and booleans, which the languages only spell differently.  Each backend's printer
(:mod:`derive.codegen.c.printer`, :mod:`derive.codegen.python.printer`) prints single
expressions; the layout of a file is its templates' job."""
from __future__ import annotations

from contextlib import contextmanager
from functools import lru_cache

import sympy as sp
from sympy.core.exprtools import decompose_power
from sympy.printing.precedence import precedence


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
def _ordered_terms(expr) -> tuple:
    """expr.as_ordered_terms(): sympy's default order of a sum's terms, by their monomials
    over the sum's generators sorted by default_sort_key, then by their coefficients.

    sympy's own code (Expr.as_ordered_terms and as_terms, sympy 1.14) but for its complex()
    of each term's numeric coefficient, which goes through evalf and as_real_imag: half the
    time of ordering the terms of the Panda's code.  A coefficient only breaks ties between
    equal monomials, which the distinct terms of a sum have only when an irrational constant
    is folded into a coefficient, so its conversion to double (complex(float(c))) orders the
    same; the special case of sympy's (a positive number plus a negative multiple of one
    factor) is kept.  tests/test_lowering.py compares the two on every sum of an arm's code."""
    special = _number_first_special_case(expr)
    if special is not None:
        return special
    gens, terms = set(), []
    for term in expr.args:
        coeff, rest = term.as_coeff_Mul()
        coeff = complex(float(coeff)) if coeff.is_Float or coeff.is_Rational else complex(coeff)
        cpart = {}
        if rest is not sp.S.One:
            for factor in sp.Mul.make_args(rest):
                if factor.is_number:
                    try:
                        coeff *= complex(factor)
                    except (TypeError, ValueError):
                        pass
                    else:
                        continue
                if not factor.is_commutative:
                    return tuple(expr.as_ordered_terms())
                base, exponent = decompose_power(factor)
                cpart[base] = exponent
                gens.add(base)
        terms.append((term, (coeff.real, coeff.imag), cpart))
    index = {g: i for i, g in enumerate(sorted(gens, key=sp.core.sorting.default_sort_key))}

    def key(item):
        _, (re, im), cpart = item
        monomial = [0] * len(index)
        for base, exponent in cpart.items():
            monomial[index[base]] = exponent
        return tuple(-m for m in monomial), (), ((bool(im), im), (re, im))
    return tuple(term for term, _, _ in sorted(terms, key=key))


def _number_first_special_case(expr):
    """sympy's Add(Number, Mul(Number, x)) with the first number positive and the second
    negative: the number first (1 - x, not -x + 1)."""
    if len(expr.args) != 2:
        return None
    key = lambda x: not isinstance(x, (sp.Number, sp.NumberSymbol))   # sympy's key
    add_args = sorted(expr.args, key=key)
    if isinstance(add_args[0], (sp.Number, sp.NumberSymbol)) and isinstance(add_args[1], sp.Mul):
        mul_args = sorted(sp.Mul.make_args(add_args[1]), key=key)
        if (len(mul_args) == 2 and isinstance(mul_args[0], sp.Number)
                and add_args[0].is_positive and mul_args[0].is_negative):
            return tuple(add_args)
    return None


@lru_cache(maxsize=1 << 16)
def _precedence(expr) -> int:
    return precedence(expr)


class BranchPrinting:
    """Min, Max, Piecewise and booleans: one logic for both languages, which differ only in
    spelling (set by each printer: fmin, fmax, true, false, ternary).

    Integers: ``int_symbols`` are the function's integer symbols.  In the integer context
    (an integer-valued expression, see :func:`doprint_integer`) literals print as integers;
    in the real context an integer symbol is converted explicitly (``cast_to_real``), and a
    comparison of two integer-valued sides is printed in integers."""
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
            return list(_ordered_terms(expr))
        return super()._as_ordered_terms(expr, order)

    def parenthesize(self, item, level, strict=False):
        # sympy's, with the precedence memoised: that of a product asks whether it could
        # extract a minus sign, which builds its negation
        p = _precedence(item) if isinstance(item, sp.Basic) else precedence(item)
        return f"({self._print(item)})" if p < level or (not strict and p <= level) else self._print(item)

    def _handle_UnevaluatedExpr(self, expr):
        return expr     # no UnevaluatedExpr in derived code: skip sympy's walk looking for one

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
