"""sympy's answers, computed as sympy computes them but without its detours.

The sign a sum is named with (``could_extract_minus_sign``, ``negated``), the order of a
sum's terms in print (``ordered_terms``), the order the CSE walks arguments in
(``ordered``), how tightly a product binds (``precedence``), and a * b, a + b, a - b of
numbers and symbols (``times``, ``plus``, ``minus``), what the assumption system deduces
from a fact (``memoised_facts``): sympy gets each by building negations and sort keys,
converting numbers through evalf, through flatten's general machinery and the assumption
system, or by running its inference rules again, which cost more than the answer.  These
functions give sympy's answers (sympy 1.14) from what the expressions already hold and hand
every case they do not cover to sympy; tests/test_canonical.py compares each with sympy's on
every call that several arms' derivations make, and the generated files are byte-identical
with them and without them.
"""
from __future__ import annotations

from contextlib import contextmanager
from functools import lru_cache

import sympy as sp
from mpmath.libmp import mpf_sign
from sympy.core.add import _addsort
from sympy.core.assumptions import _assume_rules
from sympy.core.exprtools import decompose_power
from sympy.core.facts import FactKB
from sympy.core.function import Derivative, Function
from sympy.core.parameters import global_parameters
from sympy.core.sorting import default_sort_key
from sympy.functions.elementary.piecewise import _canonical_coeff
from sympy.printing.precedence import PRECEDENCE
from sympy.printing.precedence import precedence as sympy_precedence


def mul_could_extract_minus_sign(product) -> bool:
    """Mul.could_extract_minus_sign: ``False if m == -m else (c.is_Number and c < 0)`` for
    the first argument c.  -m differs from m whenever c is a Number (no Mul has a NaN
    coefficient: it would have evaluated to NaN), and when c is not a Number both branches
    are False, so the negation need not be built."""
    c = product.args[0]
    return c.is_Number and _negative(c)


def _negative(number) -> bool:
    """number.is_extended_negative (a sympy Number) without the assumption system, which a
    new coefficient would otherwise ask: a Rational's numerator, a Float's sign."""
    if number.is_Rational:
        return number.p < 0
    if number.is_Float:
        return mpf_sign(number._mpf_) < 0
    return bool(number.is_extended_negative)


def could_extract_minus_sign(expr) -> bool:
    """expr.could_extract_minus_sign() (sympy 1.14).  A sum: more negative than positive
    terms, or, as many, ``expr.sort_key() < (-expr).sort_key()``.  A sum's sort key is that of
    its terms in as_ordered_terms order; where the first term's monomial is strictly first,
    -expr's first term is its negation, and a term's key and its negation's differ first in
    the coefficient c (c against -c), so the comparison is c < 0.  (A Dummy's key has a form
    of its own, but its length field orders d and -d as their coefficients do; a number's
    class sorts before every other, which as_ordered_terms's special case, 1 - x, cannot
    reverse.)  Equal leading monomials (sqrt(2) x - x) and that special case go through
    sympy's comparison."""
    if expr.is_Mul:
        return mul_could_extract_minus_sign(expr)
    if not expr.is_Add:
        return expr.could_extract_minus_sign()
    negative = sum(1 for term in expr.args if (mul_could_extract_minus_sign(term) if term.is_Mul
                                                 else _negative(term) if term.is_Number
                                                 else term.could_extract_minus_sign()))
    positive = len(expr.args) - negative
    if positive != negative:
        return negative > positive
    ordered, monomials = _ordered_terms_and_monomials(expr)
    if monomials is None or monomials[0] == monomials[1]:
        return bool(expr.sort_key() < (-expr).sort_key())
    return bool(ordered[0].as_coeff_Mul()[0] < 0)


def negated(expr):
    """-expr.  A sum as Add.__neg__ builds it (its terms negated, through flatten) without
    flatten's search for like terms, which negation cannot create: the negated terms sorted
    as flatten sorts them (the number first, the rest by Basic.compare).  (An infinite
    number term drops the terms it absorbs; the same ones, negated, remain.)"""
    if not (expr.is_Add and expr.is_commutative and global_parameters.distribute) or any(
            term is sp.S.ComplexInfinity for term in expr.args):
        return -expr     # (flatten puts zoo, not a Number, first as it puts a number)
    return sp.Add._from_args(in_flatten_order([-term for term in expr.args]), is_commutative=True)


def in_flatten_order(args: list) -> list:
    """The arguments of a sum or product (at most one number) in the order sympy's flatten
    leaves them: the number first, the others by Basic.compare (Add's and Mul's sort)."""
    rest = [a for a in args if not a.is_Number]
    _addsort(rest)
    return [a for a in args if a.is_Number] + rest


@lru_cache(maxsize=1 << 16)
def precedence(expr) -> int:
    """sympy's printing precedence (memoised), a product's without building its negation."""
    if type(expr) is sp.Mul:
        if any(hasattr(arg, "precedence") and isinstance(arg, Function) and arg.precedence < PRECEDENCE["Mul"]
               for arg in expr.args):
            return PRECEDENCE["Mul"]
        return PRECEDENCE["Add"] if mul_could_extract_minus_sign(expr) else PRECEDENCE["Mul"]
    return sympy_precedence(expr)


def ordered_terms(expr) -> tuple:
    """expr.as_ordered_terms(): sympy's default order of a sum's terms, by their monomials
    over the sum's generators sorted by default_sort_key, then by their coefficients.

    sympy's own code (Expr.as_ordered_terms and as_terms, sympy 1.14) but for its complex()
    of each term's numeric coefficient, which goes through evalf and as_real_imag: half the
    time of ordering the terms of the Panda's code.  A coefficient only breaks ties between
    equal monomials, which the distinct terms of a sum have only when an irrational constant
    is folded into a coefficient, so its conversion to double (complex(float(c))) orders the
    same; the special case of sympy's (a positive number plus a negative multiple of one
    factor) is kept."""
    return _ordered_terms_and_monomials(expr)[0]


@lru_cache(maxsize=1 << 16)
def _ordered_terms_and_monomials(expr) -> tuple:
    """(the terms in as_ordered_terms order, their monomials' sort keys in that order), or
    (the terms, None) where sympy's order did not come from the monomials alone (its special
    case, non-commutative factors)."""
    special = _number_first_special_case(expr)
    if special is not None:
        return special, None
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
                    return tuple(expr.as_ordered_terms()), None
                base, exponent = decompose_power(factor)
                cpart[base] = exponent
                gens.add(base)
        terms.append((term, (coeff.real, coeff.imag), cpart))
    index = {g: i for i, g in enumerate(sorted(gens, key=_generator_key))}

    def key(item):
        _, (re, im), cpart = item
        monomial = [0] * len(index)
        for base, exponent in cpart.items():
            monomial[index[base]] = exponent
        return tuple(-m for m in monomial), (), ((bool(im), im), (re, im))
    keyed = sorted(((key(item), item[0]) for item in terms), key=lambda pair: pair[0])
    return tuple(term for _, term in keyed), tuple(k[:2] for k, _ in keyed)


@lru_cache(maxsize=1 << 16)
def _generator_key(base):
    """default_sort_key of a sum's generator (a symbol, a sine, a power's base), memoised:
    the same few hundred generators recur in every sum of a function."""
    return default_sort_key(base)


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


def ordered(args) -> list:
    """list(sp.ordered(args)) for expressions: by node count, ties by default_sort_key, ties
    of both in the given order, each key computed only where the one before ties (as sympy
    does; the sort keys are the costly part).  The node counts are memoised per node: sympy
    counts every argument's whole tree again each time its parent is ordered."""
    if len(args) < 2 or any(isinstance(a, Derivative) or not isinstance(a, sp.Basic) for a in args):
        return list(sp.ordered(args))
    plain = number_then_symbols(args)
    if plain is not None:
        return plain
    by_size: dict = {}
    for a in args:
        by_size.setdefault(node_count(a), []).append(a)
    result = []
    for size in sorted(by_size):
        group = by_size[size]
        if len(group) > 1:
            by_key: dict = {}
            for a in group:
                by_key.setdefault(default_sort_key(a), []).append(a)
            group = [a for key in sorted(by_key) for a in by_key[key]]
        result += group
    return result


def number_then_symbols(args) -> list | None:
    """Arguments that are at most one number and otherwise plain symbols, in the order of both
    sp.ordered and their sort keys, without computing either: the number first (a Float has
    half a node; a number's class sorts before a symbol's), then the symbols by name (a plain
    symbol's key); None for any other arguments."""
    numbers = [a for a in args if a.is_Number]
    if len(numbers) > 1 or len(numbers) + sum(type(a) is sp.Symbol for a in args) != len(args):
        return None
    return numbers + sorted((a for a in args if not a.is_Number), key=lambda symbol: symbol.name)


@lru_cache(maxsize=1 << 17)
def node_count(expr) -> float:
    """sympy's _node_count: 1 per node, 0.5 per Float."""
    if expr.is_Float:
        return 0.5
    return 1 + sum(node_count(a) for a in expr.args)


# ---- sums and products of numbers and symbols ----------------------------------------------
#
# The derivations' 3-vector algebra multiplies and adds the graph's symbols and the robot's
# numbers, tens of thousands of times: a * b and a + b through Mul.flatten and Add.flatten
# (their caches, the assumption system, the search for powers and like terms) cost most of
# the model's derivation.  Where the operands are numbers, plain symbols and products of
# those, with no symbol repeated (no power) and no term repeated (no like terms), flatten
# only multiplies or adds the numbers and sorts the rest: times, plus and minus do that and
# hand every other case to sympy.

def times(a, b):
    """a * b: Mul(a, b) as sympy evaluates it (a Python int operand is an Integer to it)."""
    factors = _plain_factors(*_sympified(a, b))
    if factors is None:
        return a * b
    numbers, symbols = factors
    if len(set(symbols)) != len(symbols):
        return a * b
    coefficient = sp.S.One
    for number in numbers:          # as flatten multiplies them
        coefficient = coefficient * number
    if not (coefficient.is_Rational or coefficient.is_Float):
        return a * b
    if coefficient is sp.S.Zero or coefficient.is_Float and not coefficient:   # 0 * x is 0 unless x may be infinite
        return sp.S.Zero if all(s.is_finite is not False for s in symbols) else a * b
    return _flattened(sp.Mul, coefficient, symbols)


def plus(a, b):
    """a + b: Add(a, b) as sympy evaluates it."""
    return _sum(a, b, lambda: a + b)


def minus(a, b):
    """a - b: Add(a, -b) as sympy evaluates it."""
    return _sum(a, _negative_of(b), lambda: a - b)


def _sum(a, b, sympys):
    terms = _plain_terms(*_sympified(a, b))
    if terms is None:
        return sympys()
    numbers, rest = terms
    parts = [term.as_coeff_Mul()[1] for term in rest]
    if len(set(parts)) != len(parts):
        return sympys()
    coefficient = sp.S.Zero
    for number in numbers:          # as flatten adds them
        coefficient = coefficient + number
    if not (coefficient.is_Rational or coefficient.is_Float):
        return sympys()
    return _flattened(sp.Add, coefficient, rest)


def _flattened(kind, coefficient, rest: list):
    """kind(coefficient, *rest) as flatten leaves it when it only sorts: the coefficient first
    unless it is the identity, the rest sorted; one argument is itself, none the identity."""
    args = in_flatten_order(rest if coefficient is kind.identity else [coefficient, *rest])
    if not args:
        return kind.identity
    return kind._from_args(args, is_commutative=True) if len(args) > 1 else args[0]


def _sympified(a, b) -> tuple:
    """A Python int beside a sympy operand as the Integer sympy's operators make of it."""
    if type(a) is int and isinstance(b, sp.Basic):
        return sp.Integer(a), b
    if type(b) is int and isinstance(a, sp.Basic):
        return a, sp.Integer(b)
    return a, b


def _is_plain_symbol(x) -> bool:
    return type(x) is sp.Symbol and x.is_commutative


def _is_plain_product(x) -> bool:
    return x.is_Mul and x.is_commutative and all(_is_plain_symbol(f) or f.is_Number for f in x.args)


def _plain_factors(a, b):
    """(numbers, symbols) of a * b in the order Mul.flatten meets them (the operands, then the
    factors of those that are products), or None where flatten could do more than multiply
    the numbers and sort the symbols."""
    if not (global_parameters.evaluate and isinstance(a, sp.Basic) and isinstance(b, sp.Basic)):
        return None
    numbers, symbols, products = [], [], []
    for x in (a, b):
        if x.is_Number:
            numbers.append(x)
        elif _is_plain_symbol(x):
            symbols.append(x)
        elif _is_plain_product(x):
            products.append(x)
        else:
            return None
    for product in products:
        for f in product.args:
            (numbers if f.is_Number else symbols).append(f)
    return numbers, symbols


def _plain_terms(a, b):
    """(numbers, other terms) of a + b in the order Add.flatten meets them (the operands, then
    the terms of those that are sums), or None where a term is not a number, a plain symbol
    or a plain product."""
    if not (global_parameters.evaluate and isinstance(a, sp.Basic) and isinstance(b, sp.Basic)):
        return None
    seq = [a, b]
    numbers, rest = [], []
    for x in seq:                   # flatten appends a sum's terms to what it walks
        if x.is_Add and x.is_commutative:
            seq.extend(x.args)
        elif x.is_Number:
            numbers.append(x)
        elif _is_plain_symbol(x) or _is_plain_product(x):
            rest.append(x)
        else:
            return None
    return numbers, rest


def _negative_of(b):
    """-b as sympy builds it (Mul(-1, b) for a symbol)."""
    if type(b) is int:
        return -b
    if _is_plain_symbol(b):
        return sp.Mul._from_args((sp.S.NegativeOne, b), is_commutative=True)
    return negated(b) if isinstance(b, sp.Basic) else -b


# ---- the assumption system's deductions ---------------------------------------------------

#: (what the knowledge base knew, the new facts) -> the entries deduce_all_facts writes
_DEDUCTIONS: dict = {}
_DEDUCTIONS_KEPT = 1 << 14
_deduce_all_facts = FactKB.deduce_all_facts


def _memoised_deduce_all_facts(kb, facts):
    """FactKB.deduce_all_facts: the knowledge base updated with every implication of facts.
    The update depends only on what kb already knows and on the facts, and a derivation asks
    for a few hundred distinct ones some 6,000 times (each new sum or product asked about a
    property copies its class's facts and deduces, each answer found is deduced from): the
    entries written are kept per (kb's items, facts) and written again in the same order, so
    that the dict, its order included, is the one sympy's rules give."""
    items = tuple(facts.items()) if isinstance(facts, dict) else tuple(facts)
    if kb.rules is not _assume_rules:
        return _deduce_all_facts(kb, items)
    key = (frozenset(kb.items()), items)
    writes = _DEDUCTIONS.get(key)
    if writes is None:
        before = dict(kb)
        _deduce_all_facts(kb, items)       # raises InconsistentAssumptions as it would
        writes = tuple((k, v) for k, v in kb.items() if k not in before or before[k] is not v)
        if len(_DEDUCTIONS) < _DEDUCTIONS_KEPT:
            _DEDUCTIONS[key] = writes
        return None
    for k, v in writes:
        kb[k] = v
    return None


@contextmanager
def memoised_facts():
    """FactKB.deduce_all_facts memoised (``_memoised_deduce_all_facts``) while the block runs
    (process-wide, as any patch of sympy; nested blocks keep the outer one's)."""
    if FactKB.deduce_all_facts is _memoised_deduce_all_facts:
        yield
        return
    FactKB.deduce_all_facts = _memoised_deduce_all_facts
    try:
        yield
    finally:
        FactKB.deduce_all_facts = _deduce_all_facts


def canonical_condition(relation):
    """What Piecewise makes of a relational condition (sympy 1.14's _canonical_coeff: the
    canonical form, then the left side's number and coefficient moved to the right side,
    -2 x + 1 < 0 as x > 1/2), built unevaluated.  tests/test_canonical.py compares saturate with
    sympy's on every saturation the laws of two arms make, and the lowering's Piecewise
    (codegen.program.as_built) with sympy's on every one two arms' lowering builds."""
    relation = relation.canonical
    if not relation.is_Relational or relation.rhs.is_Boolean or not isinstance(relation.lhs, sp.Expr):
        return _canonical_coeff(relation)
    b, rest = relation.lhs.as_coeff_Add(rational=True)
    m, lhs = rest.as_coeff_Mul(rational=True)
    rhs = (relation.rhs - b) / m
    return (relation.reversed.func if m < 0 else relation.func)(lhs, rhs, evaluate=False)
