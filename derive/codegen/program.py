"""Language-neutral function specs and the one CSE that every backend shares.

A :class:`FunctionSpec` says what a generated function is (name, docstring, inputs and
outputs with shapes, output expressions over the derivation graph).  :func:`lower` turns it
into a :class:`Program`: the temporaries the outputs need, after one common-subexpression
elimination, in dependency order and renamed ``t0, t1, ...``.  The C printer, the Python
printer and the CasADi builder all walk the same Program, so the languages carry the same
intermediate terms in the same order.
"""
from __future__ import annotations

from collections import Counter
from contextlib import contextmanager
from dataclasses import dataclass
from functools import cache, cached_property, lru_cache

import sympy as sp
from sympy.core.basic import Basic
from sympy.core.containers import Tuple
from sympy.core.relational import _Inequality
from sympy.functions.elementary.miscellaneous import MinMaxBase
from sympy.functions.elementary.piecewise import ExprCondPair, Piecewise

from ..canonical import canonical_condition, in_flatten_order, ordered
from ..mechanics.graph import Graph
from .cse import cse


@dataclass(frozen=True)
class Argument:
    """An input or output: a scalar (shape ()), an array (row-major), or a struct whose
    ``fields`` are Arguments themselves (``struct`` names its C type).  An output with the
    name of an input is the same object updated in place (a controller's state)."""
    name: str
    shape: tuple[int, ...]
    doc: str
    symbols: tuple = ()         # inputs: the symbols, flattened row-major
    expressions: tuple = ()     # outputs: the expressions, flattened row-major
    fields: tuple = ()          # struct members (Arguments)
    struct: str = ""            # struct type name without the robot prefix
    kind: str = "real"          # "real", or "int" (a counter or flag: int32_t in C, int in Python)

    @property
    def size(self) -> int:
        if self.fields:
            return sum(f.size for f in self.fields)
        size = 1
        for s in self.shape:
            size *= s
        return size

    def elements(self):
        """(field or None, index within it) for each flat element."""
        if not self.fields:
            return [(None, k) for k in range(self.size)]
        return [(f, k) for f in self.fields for k in range(f.size)]


class SpecError(ValueError):
    """A function spec that cannot be generated; the message names the function."""


@dataclass(frozen=True)
class FunctionSpec:
    """A generated function; checked when built, so that a wrong spec fails at derivation
    with the function's name, never later in a compiler or at call time."""
    name: str
    doc: str
    inputs: tuple[Argument, ...]
    outputs: tuple[Argument, ...]

    def __post_init__(self):
        def fail(message):
            raise SpecError(f"function {self.name!r}: {message}")
        if not self.name.isidentifier():
            fail("the name is not an identifier")
        for kind, args in (("input", self.inputs), ("output", self.outputs)):
            names = [a.name for a in args]
            for duplicate in sorted(_repeated(names)):
                fail(f"two {kind}s are named {duplicate!r}")
            for arg in args:
                _check_argument(arg, kind, fail)
        symbols = [s for a in self.inputs for s in a.symbols]
        for duplicate in sorted({s.name for s in _repeated(symbols)}):
            fail(f"input symbol {duplicate} appears twice")


def _repeated(items) -> list:
    """The items that occur more than once."""
    return [item for item, count in Counter(items).items() if count > 1]


def _check_argument(arg: Argument, kind: str, fail) -> None:
    where = f"{kind} {arg.name!r}"
    if not arg.name.isidentifier():
        fail(f"{where}: the name is not an identifier")
    if arg.fields:
        names = [f.name for f in arg.fields]
        for duplicate in sorted(_repeated(names)):
            fail(f"{where}: two fields are named {duplicate!r}")
        for f in arg.fields:
            _check_argument(f, f"{kind} {arg.name!r} field", fail)
    values = arg.symbols if kind.startswith("input") else arg.expressions
    what = "symbols" if kind.startswith("input") else "expressions"
    if arg.fields and not values:
        return
    if len(values) != arg.size:
        fail(f"{where} has shape {arg.shape or '()'} (size {arg.size}) but {len(values)} {what}")


@dataclass
class Program:
    spec: FunctionSpec
    temporaries: list[tuple[sp.Symbol, sp.Expr]]
    outputs: list[list[sp.Expr]]                 # one flat list per output argument

    @cached_property
    def ops(self) -> Counter:
        """Operation counts (count_ops), counted when first asked for: derive -q never asks."""
        return count_ops(self.expressions())

    def expressions(self) -> list[sp.Expr]:
        """Every expression the program evaluates: temporaries, then outputs."""
        return [e for _, e in self.temporaries] + [sp.sympify(e) for out in self.outputs for e in out]


def lower(spec: FunctionSpec, graph: Graph) -> Program:
    """Dead-code elimination, one CSE, topological order (the inputs' sines and cosines
    first), renaming."""
    defs = _needed_definitions(graph, [e for out in spec.outputs for e in out.expressions])
    def_symbols = list(defs)
    exprs = [defs[s] for s in def_symbols] + [sp.sympify(e) for out in spec.outputs for e in out.expressions]
    with as_built():
        replacements, reduced = cse(exprs, sp.numbered_symbols("_c", real=True))
        assignments = dict(replacements)
        assignments.update(zip(def_symbols, reduced[:len(def_symbols)]))
        flat_outputs = reduced[len(def_symbols):]
        ordered = _trig_of_inputs_first(_topological(assignments, flat_outputs),
                                        {s for a in spec.inputs for s in a.symbols})
        # Bare aliases (t = u) left by the CSE are substituted away; the others are renamed t0, t1...
        rename, aliased, temporaries = {}, set(), []
        renamed = _Renaming(rename, aliased)
        for old, expr in ordered:
            expr = renamed(sp.sympify(expr))
            if expr.is_Atom:
                rename[old] = expr
                aliased.add(old)
            else:
                rename[old] = sp.Symbol(f"t{len(temporaries)}", real=True)
                temporaries.append((rename[old], expr))
        flat_outputs = [renamed(sp.sympify(e)) for e in flat_outputs]
    _check_inputs_cover(spec, temporaries, flat_outputs)
    outputs, start = [], 0
    for out in spec.outputs:
        outputs.append(flat_outputs[start:start + out.size])
        start += out.size
    return Program(spec, temporaries, outputs)


class _Renaming:
    """expr.xreplace(rename) for the lowering's renaming, without rebuilding every sum and
    product through sympy's evaluation (a tenth of a 7-joint arm's derive).

    Symbols renamed to fresh symbols (t0, t1 ...: distinct from each other and from every
    symbol left alone) change no sum or product but the order of its arguments, so sums and
    products are rebuilt from their renamed arguments sorted as sympy's flatten sorts them
    (the number first, the rest by ``Basic.compare``).  A symbol renamed to an atom (a bare
    alias the CSE left, t = u) could merge terms or factors: an expression holding one goes
    through xreplace.  Every other node is rebuilt as xreplace rebuilds it."""

    def __init__(self, rename: dict, aliased: set):
        self.rename, self.aliased, self.memo = rename, aliased, {}

    def __call__(self, expr):
        if self.aliased and not self.aliased.isdisjoint(free_symbols(expr)):
            return expr.xreplace(self.rename)
        return self._walk(expr)

    def _walk(self, expr):
        if expr.is_Atom:
            return self.rename.get(expr, expr)
        if expr in self.memo:
            return self.memo[expr]
        args = [self._walk(a) for a in expr.args]
        if all(new is old for new, old in zip(args, expr.args)):
            result = expr
        elif expr.is_Add or expr.is_Mul:
            result = type(expr)._from_args(in_flatten_order(args), is_commutative=expr.is_commutative)
        else:
            result = expr.func(*args)
        self.memo[expr] = result
        return result


@contextmanager
def as_built():
    """Min, Max and inequalities built without sympy's evaluation, and Piecewise by a
    shortcut of it (_piecewise_rebuilt), while the laws are built (pipeline._wrapped_laws)
    and while a function is lowered (the CSE, the renaming, the Piecewise's canonical form of
    its conditions).

    Evaluating Min(a, b) asks the assumption system whether a >= b, a <= b or their
    factored difference decide it: 10-100 ms for arguments of a dozen operations, most of
    a controller's lowering; evaluating a >= b asks whether a - b is nonnegative, and keeps
    a >= b when it cannot tell.  A law's conditions compare what its inputs make (|s| with
    eps/2, a weight norm with its bound, a counter with its cap): the assumption system
    cannot decide them, the values being known only at run time, and a law whose condition
    it could decide would hold a branch that never runs.  The lowering only names some of
    their subterms (the CSE), renames symbols and divides an inequality by a positive number
    (Piecewise), which hides information from the assumption system and cannot decide what
    it could not.  Unevaluated construction still merges equal arguments of Min and Max and
    orders them as evaluation would, and builds the inequality that evaluation keeps, so the
    printed code is the same.  An inequality of two numbers is still decided: sympy's own
    code compares numbers (-1 > -oo) through it.  tests/test_canonical.py compares every
    construction of two arms' laws and lowering with sympy's evaluation.  The classes are
    patched process-wide meanwhile: sympy used from another thread would build its Min, Max,
    inequalities and Piecewise this way too."""
    built, inequality = MinMaxBase.__dict__["__new__"], _Inequality.__dict__["__new__"]
    piecewise = Piecewise.__dict__["__new__"]
    MinMaxBase.__new__ = staticmethod(lambda cls, *args, **options: built.__func__(cls, *args, **{**options, "evaluate": False}))
    _Inequality.__new__ = staticmethod(_symbolic_unevaluated(inequality.__func__))
    Piecewise.__new__ = staticmethod(_piecewise_rebuilt(piecewise.__func__))
    try:
        yield
    finally:
        MinMaxBase.__new__, _Inequality.__new__, Piecewise.__new__ = built, inequality, piecewise


def _piecewise_rebuilt(new):
    """Piecewise.__new__ while lowering: a Piecewise of the laws rebuilt with some subterms
    named (the CSE) or symbols renamed is evaluated as sympy's Piecewise.eval would, without
    its walk of every condition and the comparisons that walk makes.

    Evaluation puts every relational of a condition in canonical form (canonical_condition:
    naming a side as a symbol can turn it round, a > t5 into t5 < a), then drops conditions
    that repeat or contradict earlier ones and merges neighbours with the same value.  The
    laws' Piecewise were evaluated (or built canonical, law.saturate) over the graph's
    symbols, and naming distinct subterms by distinct symbols can make no two of their
    conditions or values equal, so only the canonical form can change.  This path takes a
    Piecewise whose conditions are relationals, disjunctions of relationals, conditions
    without relationals (a symbol the CSE named, IsFinite(q0), conjunctions of those) or
    True, and whose values hold no Piecewise at their top; it builds the canonical
    conditions, checks that no condition repeats, contradicts an earlier one or shares its
    neighbour's value, and builds the result unevaluated.  Any other Piecewise, and any that
    fails a check, goes to sympy's evaluation.  The relationals inside a side are left as
    they are: the lowering rebuilds from the leaves up, so they are in canonical form
    already.  tests/test_canonical.py compares every Piecewise two arms' lowering builds
    with sympy's evaluation."""
    def built(cls, *args, **options):
        if options:
            return new(cls, *args, **options)
        pairs, seen = [], set()
        for arg in args:
            pair = ExprCondPair(*getattr(arg, "args", arg))      # as Piecewise.__new__ makes it
            expr, cond = pair.args
            if cond is sp.false:        # dropped before any evaluation
                continue
            if cond.is_Relational:
                cond = canonical_condition(cond)
                if not cond.is_Relational or cond.negated.canonical in seen:
                    return new(cls, *args)
                pair = Tuple.__new__(ExprCondPair, expr, cond)
            elif isinstance(cond, sp.Or) and all(c.is_Relational or _without_relationals(c) for c in cond.args):
                # evaluated, as the walk that puts its relationals in canonical form rebuilds it
                cond = sp.Or(*[canonical_condition(c) if c.is_Relational else c for c in cond.args])
                if not isinstance(cond, sp.Or):
                    return new(cls, *args)
                pair = Tuple.__new__(ExprCondPair, expr, cond)
            elif not _without_relationals(cond):
                return new(cls, *args)
            if isinstance(expr, Piecewise) or cond in seen or (pairs and pairs[-1].expr == expr):
                return new(cls, *args)
            seen.add(cond)
            pairs.append(pair)
            if cond is sp.true:
                break
        if len(pairs) < 2:
            return new(cls, *args)
        return Basic.__new__(cls, *pairs)
    return built


def _without_relationals(condition) -> bool:
    """True, a symbol (a condition the CSE named), or a conjunction of such and of
    functions of atoms that are not relationals (IsFinite(q0)): nothing the evaluation of a
    Piecewise would put in canonical form."""
    def plain(c):
        return c.is_Atom or not c.is_Relational and all(a.is_Atom for a in c.args)
    return plain(condition) if not isinstance(condition, sp.And) else all(plain(c) for c in condition.args)


def _symbolic_unevaluated(new):
    def built(cls, lhs, rhs, **options):
        numbers = getattr(lhs, "is_number", True) and getattr(rhs, "is_number", True)
        return new(cls, lhs, rhs, **(options if numbers else {**options, "evaluate": False}))
    return built


def _check_inputs_cover(spec: FunctionSpec, temporaries, outputs) -> None:
    """Every symbol the function reads must be one of its inputs (or a temporary)."""
    known = {s for a in spec.inputs for s in a.symbols} | {t for t, _ in temporaries}

    def unknown(expr):   # the first in a deterministic order, for the message
        return next((s for s in symbols_in(expr) if s not in known), None) if free_symbols(expr) - known else None
    start = 0
    for arg in spec.outputs:
        for expr in outputs[start:start + arg.size]:
            if (symbol := unknown(expr)) is not None:
                raise SpecError(f"function {spec.name!r}: output {arg.name!r} uses {symbol}, "
                                "which is not an input")
        start += arg.size
    for t, expr in temporaries:
        if (symbol := unknown(expr)) is not None:
            raise SpecError(f"function {spec.name!r}: an intermediate uses {symbol}, "
                            "which is not an input")


def _needed_definitions(graph: Graph, roots) -> dict:
    """Definitions reachable from the roots, in the graph's (dependency-respecting) order."""
    needed, stack = set(), [sp.sympify(r) for r in roots]
    while stack:
        expr = stack.pop()
        for atom in free_symbols(expr):     # a set: the order of the walk does not matter
            if atom in graph.definitions and atom not in needed:
                needed.add(atom)
                stack.append(graph.definitions[atom])
    return {s: e for s, e in graph.definitions.items() if s in needed}


@lru_cache(maxsize=1 << 17)
def free_symbols(expr) -> frozenset:
    """expr.free_symbols, memoised per node: sympy walks the whole tree at every call, and
    the graph's definitions are asked once for every function that needs them.  A node whose
    class keeps Basic's definition (the union of its arguments') is the union of its
    arguments' memoised sets; any other (a symbol, a class of its own) is asked."""
    if expr.args and _basic_free_symbols(type(expr)):
        return frozenset().union(*(free_symbols(a) for a in expr.args))
    return frozenset(expr.free_symbols)


@cache
def _basic_free_symbols(cls) -> bool:
    return next(k for k in cls.__mro__ if "free_symbols" in k.__dict__) is sp.Basic


@lru_cache(maxsize=1 << 17)
def symbols_in(expr) -> tuple:
    """Symbols of an expression in a deterministic order (free_symbols is a set, whose order
    changes with the hash seed: generated files must not): those of
    ``preorder_traversal(expr, keys=True)``, with repeats.  Memoised per node: the graph's
    definitions are walked once for every function that needs them."""
    if expr.is_Symbol:
        return (expr,)
    bearing = [arg for arg in expr.args if symbols_in(arg)]
    if len(bearing) <= 1:        # the symbol-free arguments' places change nothing
        return symbols_in(bearing[0]) if bearing else ()
    return tuple(s for arg in ordered(bearing) for s in symbols_in(arg))


def _topological(assignments: dict, roots) -> list:
    """Assignments needed by the roots, each after its dependencies, in first-use order."""
    done, order = set(), []
    for root in roots:
        stack = [(sym, False) for sym in reversed(symbols_in(sp.sympify(root)))]
        while stack:
            sym, expanded = stack.pop()
            if sym in done or sym not in assignments:
                continue
            if expanded:
                done.add(sym)
                order.append((sym, assignments[sym]))
                continue
            stack.append((sym, True))
            stack.extend((d, False) for d in reversed(symbols_in(assignments[sym])) if d not in done)
    return order


def _trig_of_inputs_first(ordered: list, inputs: set) -> list:
    """The sines and cosines that depend on the inputs alone (with what they need), moved to
    the top, the rest in the same order.

    In first-use order each joint's sin and cos sits inside the recursion, right before the
    link that needs it, and waits on nothing but still delays that link by its own latency
    (a range reduction and two polynomials, some 50 cycles).  At the top they are
    independent of each other and of the recursion, so an out-of-order processor overlaps
    them: the Panda's inverse dynamics went from 240 to 212 ns (own sin and cos, -O3
    -march=native; benchmarks/bench_pinocchio.py times it against Pinocchio), and on the
    Cortex-M4F the counts stayed within a few instructions (benchmarks/qemu_instructions.py).
    No operation is added or removed.  The temporaries are numbered in the new order, and the
    printers order a sum's terms by name, so a sum of three or more terms may be added in
    another order than before: the same value to rounding, not always to the bit."""
    input_only, hoisted = set(inputs), set()
    for sym, expr in ordered:
        if free_symbols(sp.sympify(expr)) <= input_only:
            input_only.add(sym)
            if isinstance(expr, (sp.sin, sp.cos)):
                hoisted.add(sym)
    for sym, expr in reversed(ordered):  # what they read comes before them: input-only too
        if sym in hoisted:
            hoisted |= free_symbols(sp.sympify(expr)) - inputs
    return ([(s, e) for s, e in ordered if s in hoisted]
            + [(s, e) for s, e in ordered if s not in hoisted])


# ---- operation counts ----------------------------------------------------------------------

TRIG = (sp.sin, sp.cos, sp.tan, sp.asin, sp.acos, sp.atan, sp.atan2)


def count_ops(exprs) -> Counter:
    """Floating-point operations as printed: an n-term sum is n-1 additions (a subtraction
    counts as an addition), an n-factor product n-1 multiplications (a factor -1 is free,
    it turns an addition into a subtraction), x**k for integer k is |k|-1 multiplications
    (plus a division when k < 0), sqrt and trig functions are counted apart."""
    ops = Counter()
    for expr in exprs:
        for node in sp.preorder_traversal(sp.sympify(expr)):
            if node.is_Add:
                ops["add"] += len(node.args) - 1
            elif node.is_Mul:
                factors = [a for a in node.args if not (a.is_Number and a == -1)]
                ops["mul"] += max(len(factors) - 1, 0)
            elif node.is_Pow:
                _count_pow(node, ops)
            elif isinstance(node, TRIG):
                ops["trig"] += 1
            elif isinstance(node, sp.Function):
                ops["other"] += 1
    ops["total"] = ops["add"] + ops["mul"] + ops["div"] + ops["trig"] + ops["sqrt"] + ops["other"]
    return ops


def _count_pow(node, ops):
    exponent = node.exp
    if exponent == sp.Rational(1, 2):
        ops["sqrt"] += 1
    elif exponent == -1:
        ops["div"] += 1
    elif exponent.is_Integer:
        ops["mul"] += abs(int(exponent)) - 1
        ops["div"] += int(exponent) < 0
    else:
        ops["other"] += 1
