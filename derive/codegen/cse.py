"""The lowering's one common-subexpression elimination: sympy's ``cse(exprs, symbols,
order="canonical")`` with no optimizations, the same result to the argument, cheaper.

sympy's cse is ``opt_cse`` then ``tree_cse``, which finds the repeated subexpressions and
rebuilds every expression with them named, walking the arguments of each sum and product in
``sp.ordered`` order so that the names do not depend on hashes.  ``opt_cse`` is sympy 1.14's
for expressions (no matrices), but for its test whether a sum or product could extract a
minus sign and the negation it then builds (``derive.canonical``: the same answers without
building both sort keys and without flatten's search for like terms).
``tree_cse`` is rewritten here (sympy 1.14's, without its matrix and RootOf cases,
which derived code never holds) with two shortcuts that do not change its result:

* arguments are ordered as ``sp.ordered`` orders them by ``derive.canonical.ordered``
  (without sort keys when they are a number and plain symbols, with memoised node counts
  otherwise);
* a sum or product whose arguments only had subexpressions replaced by fresh symbols is
  rebuilt from its new arguments in flatten's canonical order (the numbers multiplied into
  one coefficient first, the rest by ``Basic.compare``) instead of through sympy's evaluation:
  fresh symbols cannot make terms or factors merge.  Where evaluation could change more (a
  nested sum in a sum, a number times a sum, which sympy distributes), it is kept.

Together they were a third of the CSE's time on the Panda.  tests/test_lowering.py compares
this with sympy's cse on every function of an arm with every controller.
"""
from __future__ import annotations

import sympy as sp
from sympy.core.containers import OrderedSet
from sympy.simplify.cse_main import Unevaluated, match_common_args
from sympy.utilities.iterables import iterable, topological_sort

from ..canonical import could_extract_minus_sign, in_flatten_order, negated, ordered


def cse(exprs: list, symbols) -> tuple[list, list]:
    """(replacements, reduced expressions), as sp.cse(exprs, symbols=symbols,
    order="canonical") returns them for expressions (not matrices)."""
    exprs = list(exprs)
    return tree_cse(exprs, iter(symbols), opt_cse(exprs))


def opt_cse(exprs: list) -> dict:
    """sympy's opt_cse(exprs, order="canonical") for expressions: the negative sums and
    products named as -1 times their negation, the common arguments of sums and of products
    (match_common_args) as substitutions."""
    opt_subs, adds, muls = {}, OrderedSet(), OrderedSet()
    seen, collapsible = set(), set()

    def find_opts(expr):
        if not isinstance(expr, sp.Basic) or expr.is_Atom or expr.is_Order:
            return
        if expr in seen:
            return
        seen.add(expr)
        for arg in expr.args:
            find_opts(arg)
        if could_extract_minus_sign(expr):
            negation = negated(expr)    # sympy's Add(*(-term for term in expr.args)) for a sum
            if not negation.is_Atom:
                opt_subs[expr] = Unevaluated(sp.Mul, (sp.S.NegativeOne, negation))
                seen.add(negation)
                expr = negation
        if expr.is_Mul or expr.is_Add:
            (collapsible if len(expr.args) == 1 else muls if expr.is_Mul else adds).add(expr)
        elif expr.is_Pow and expr.exp.could_extract_minus_sign():
            opt_subs[expr] = Unevaluated(sp.Pow, (sp.Pow(expr.base, -expr.exp), -1))

    for e in exprs:
        find_opts(e)
    edges = [(s, s.args[0]) for s in collapsible if s.args[0] in collapsible]
    for e in reversed(topological_sort((collapsible, edges))):
        opt_subs[e] = opt_subs.get(e.args[0], e.args[0])
    commutative_muls = OrderedSet()
    for m in muls:
        if m.is_commutative:
            # args_cnc's commutative part is all its arguments (a negative coefficient, which
            # it would split off, was negated above; -1 it keeps), and the lowering's products
            # are evaluated, so rebuilding the product from them would give it back
            if len(m.args) > 1:
                commutative_muls.add(m)
            continue
        c, nc = m.args_cnc(cset=False)
        if c:
            c_mul = m.func(*c)
            if nc:
                opt_subs[m] = m.func(*nc) if c_mul == 1 else m.func(c_mul, m.func(*nc), evaluate=False)
            if len(c) > 1:
                commutative_muls.add(c_mul)
    match_common_args(sp.Add, adds, opt_subs)
    match_common_args(sp.Mul, commutative_muls, opt_subs)
    return opt_subs


def tree_cse(exprs: list, symbols, opt_subs: dict) -> tuple[list, list]:
    to_eliminate, seen = set(), set()
    excluded = set()

    def find_repeated(expr):
        if not isinstance(expr, (sp.Basic, Unevaluated)):
            return
        if isinstance(expr, sp.Basic) and (expr.is_Atom or expr.is_Order):
            if expr.is_Symbol:
                excluded.add(expr.name)
            return
        if iterable(expr):
            args = expr
        else:
            if expr in seen:
                to_eliminate.add(expr)
                return
            seen.add(expr)
            expr = opt_subs.get(expr, expr)
            args = expr.args
        for arg in args:
            find_repeated(arg)

    for e in exprs:
        if isinstance(e, sp.Basic):
            find_repeated(e)

    names = (s for s in symbols if s.name not in excluded)
    replacements, subs = [], {}

    def rebuild(expr):
        if not isinstance(expr, (sp.Basic, Unevaluated)) or not expr.args:
            return expr
        if iterable(expr):
            return expr.func(*[rebuild(arg) for arg in expr.args])
        if expr in subs:
            return subs[expr]
        original = expr
        expr = opt_subs.get(expr, expr)
        if isinstance(expr, sp.Mul):
            c, nc = expr.args_cnc()
            args = nc if c == [1] else ordered(c) + nc
        elif isinstance(expr, sp.Add):
            args = ordered(list(expr.args))
        else:
            args = expr.args
        new_args = [rebuild(arg) for arg in args]
        if isinstance(expr, Unevaluated) or not isinstance(args, list):
            # sympy's compares a list with a tuple here, never equal: always rebuilt
            new_expr = _unevaluated_rebuilt(expr, new_args)
        elif new_args != args:
            new_expr = _rebuilt(expr, new_args)
        else:
            new_expr = expr
        if original in to_eliminate:
            symbol = next(names)
            subs[original] = symbol
            replacements.append((symbol, new_expr))
            return symbol
        return new_expr

    return replacements, [rebuild(e) if isinstance(e, sp.Basic) else e for e in exprs]


def _rebuilt(expr, new_args: list):
    """type(expr)(*new_args) for a sum or product: from the arguments in canonical order
    where evaluation could only sort them (the terms' non-numeric parts, or the factors'
    bases, distinct and not numbers; no sum in a sum or a product; a product's numbers
    multiplied into one finite, non-zero coefficient and no sum among its factors, which
    sympy would distribute the coefficient over), else through sympy's evaluation."""
    kind = type(expr)
    numbers = [a for a in new_args if a.is_Number]
    rest = [a for a in new_args if not a.is_Number]
    if (expr.is_commutative and rest and not any(type(a) is kind or a.is_number for a in rest)
            and _distinct(a.as_coeff_Mul()[1] if kind is sp.Add else a.as_base_exp()[0] for a in rest)):
        if kind is sp.Add and len(numbers) <= 1:
            return sp.Add._from_args(in_flatten_order(new_args), is_commutative=True)
        if kind is sp.Mul and not any(a.is_Add or a.as_base_exp()[0].is_number for a in rest):
            coefficient = sp.Mul(*numbers)
            if coefficient.is_finite and not coefficient.is_zero:
                head = [] if coefficient is sp.S.One else [coefficient]
                return sp.Mul._from_args(in_flatten_order(head + rest), is_commutative=True)
    return expr.func(*new_args)


def _unevaluated_rebuilt(expr, new_args: list):
    """expr.func(*new_args) for what opt_cse left unevaluated or any other node.  Its
    negative sums and products are -1 times their negation; where the negation was not named
    it comes back as a sum, over which sympy distributes the -1, or as a product, whose
    coefficient sympy multiplies by it.  Both are negated directly, as their __neg__ builds
    them (canonical.negated for a sum), without flatten's search for like terms or factors,
    which negation cannot create."""
    if expr.func is sp.Mul and len(new_args) == 2 and new_args[0] is sp.S.NegativeOne:
        negation = new_args[1]
        if negation.is_Add:
            return negated(negation)
        if negation.is_Mul and negation.is_commutative and negation.args[0] is not sp.S.ComplexInfinity:
            return -negation
    return expr.func(*new_args)


def _distinct(items) -> bool:
    items = list(items)
    return len(set(items)) == len(items)
