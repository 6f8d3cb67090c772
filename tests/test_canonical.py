"""derive/canonical.py and the printers' shortcuts give sympy's answers.

Each shortcut replaces a sympy computation whose result the generated code depends on (the
sign under which a sum is named, the order of a sum's terms, a product's precedence, the
printed text), so each is compared with the sympy code it replaces: on every call that
arms' derivations make, and on expressions built to reach the cases that go through sympy."""
from __future__ import annotations

from pathlib import Path

import pytest
import sympy as sp
from sympy.printing.c import C89CodePrinter
from sympy.printing.codeprinter import CodePrinter
from sympy.printing.precedence import precedence as sympy_precedence
from sympy.printing.printer import Printer
from sympy.printing.str import StrPrinter
from talon_robotics.derive import canonical, pipeline
from talon_robotics.derive.codegen import cse
from talon_robotics.derive.codegen.c.printer import CPrinter
from talon_robotics.derive.codegen.python.printer import PythonPrinter
from talon_robotics.derive.input.robot import load_robot
from talon_robotics.derive.mechanics import graph

ROOT = Path(__file__).resolve().parent.parent
x, y, z = sp.symbols("x y z", real=True)
d = sp.Dummy("d")
A, B = sp.symbols("A B", commutative=False)
n = sp.Symbol("n", negative=True)
w = sp.Symbol("w")     # no assumptions: oo and zoo do not absorb it

# sums and products that reach every branch: ties of negative and positive terms with
# distinct monomials (the shortcut), with equal monomials (sqrt(2) x - x), as_ordered_terms's
# special case (1 - x) and its mirror, two terms with a number, a Dummy, non-commutative
# factors, floats and non-finite coefficients
CRAFTED = [x - y, y - x, -x + y + z - 2 * x * y, 1 - x, x - 1, -1 - x, 2 - 3 * x, -2 + 3 * x,
           sp.sqrt(2) * x - x, x - sp.sqrt(2) * x, sp.pi - x, x - sp.pi, d - x, x - d, -d + y,
           sp.Float(0.5) * x - sp.Float(0.25) * y, -sp.Float(0.5) * x + sp.Float(0.25) * y,
           x**2 - x, x - x**2, sp.sin(x) - sp.cos(x), sp.cos(x) - sp.sin(x), -x * y + z * x - y * z + 1,
           A * B - B * A, -2 * x * y, 2 * x * y, -x * y, sp.oo * x, -sp.oo * x, sp.zoo * x,
           x * y - x * y**2 + x**2 * y - x**2, sp.exp(x) - sp.exp(y), -(x + y) * z, -sp.Rational(1, 3) * x,
           n * x, n * sp.sin(x), n * sp.sin(x) - y + z, 1 + n, 3 - x - y, sp.Float(-1.5) + x * y - 2 * z,
           w - sp.oo, sp.oo * x + w, w + sp.zoo, sp.Float(0.5) * x - x * y * sp.Rational(2, 3) - y]


def _agrees(expr) -> bool:
    negation = -expr
    assert canonical.negated(expr) == negation and canonical.negated(expr).args == negation.args, expr
    if expr.is_Mul:
        assert canonical.mul_could_extract_minus_sign(expr) == expr.could_extract_minus_sign(), expr
    assert canonical.could_extract_minus_sign(expr) == expr.could_extract_minus_sign(), expr
    assert canonical.precedence(expr) == sympy_precedence(expr), expr
    if expr.is_Add and expr.is_commutative:
        assert canonical.ordered_terms(expr) == tuple(expr.as_ordered_terms()), expr
    return True


@pytest.mark.parametrize("expr", CRAFTED, ids=str)
def test_crafted_sums_and_products(expr):
    assert _agrees(expr)
    assert _agrees(-expr)


def test_the_crafted_cases_reach_both_branches_of_a_tie():
    """The shortcut and sympy's sort keys both decide ties above (else the test above would
    not test the shortcut)."""
    ties = [e for e in CRAFTED if e.is_Add and e.is_commutative
            and 2 * sum(canonical.could_extract_minus_sign(t) for t in e.args) == len(e.args)]
    monomials = [canonical._ordered_terms_and_monomials(e)[1] for e in ties]
    shortcut = [e for e, m in zip(ties, monomials) if m is not None and m[0] != m[1]]
    assert len(shortcut) >= 10 and len(ties) - len(shortcut) >= 3, (ties, shortcut)
    assert {canonical.could_extract_minus_sign(e) for e in shortcut} == {True, False}


def test_every_sign_negation_and_order_the_derivations_ask_is_sympys(monkeypatch):
    """Graph.let and the CSE ask for the sign of every sum and product they name, and negate
    those that extract one; the CSE and the lowering order arguments as sp.ordered does; the
    3-vector algebra multiplies, adds and subtracts: on every such call of a 3-joint arm with
    every controller, a prismatic arm and the paper's drone arm (flight controller and
    coupled model too), the answer, the negation, the order and the result are sympy's."""
    from talon_robotics.derive.codegen import program
    from talon_robotics.derive.mechanics import spatial
    calls, negations, orders, arithmetic = [], [], [], []

    def compared(fast, operator):
        def both(a, b):
            result, expected = fast(a, b), operator(a, b)
            assert result == expected and type(result) is type(expected), (a, b)
            assert getattr(result, "args", ()) == getattr(expected, "args", ()), (a, b)
            arithmetic.append(fast.__name__)
            return result
        return both
    for module in (graph, spatial):
        monkeypatch.setattr(module, "times", compared(canonical.times, lambda a, b: a * b))
        monkeypatch.setattr(module, "plus", compared(canonical.plus, lambda a, b: a + b))
        monkeypatch.setattr(module, "minus", compared(canonical.minus, lambda a, b: a - b))

    def ordered(args):
        result = canonical.ordered(args)
        assert result == list(sp.ordered(args)), args
        orders.append(len({canonical.node_count(a) for a in args}) < len(args))
        return result
    monkeypatch.setattr(cse, "ordered", ordered)
    monkeypatch.setattr(program, "ordered", ordered)
    program.symbols_in.cache_clear()

    def negated(expr):
        negation = canonical.negated(expr)
        assert negation == -expr and negation.args == (-expr).args, expr
        negations.append(expr.is_Add)
        return negation
    monkeypatch.setattr(graph, "negated", negated)
    monkeypatch.setattr(cse, "negated", negated)

    def both(expr):
        answer = canonical.could_extract_minus_sign(expr)
        assert answer == expr.could_extract_minus_sign(), expr
        calls.append(expr.is_Add and 2 * sum(t.could_extract_minus_sign() for t in expr.args) == len(expr.args))
        return answer
    monkeypatch.setattr(graph, "could_extract_minus_sign", both)
    monkeypatch.setattr(cse, "could_extract_minus_sign", both)
    pipeline.derive_all(load_robot(ROOT / "tests" / "robots" / "chain3_standard.yaml"))
    pipeline.derive_all(load_robot(ROOT / "tests" / "robots_prismatic" / "stanford_modified.yaml"), controllers=())
    pipeline.run(load_robot(ROOT / "derive" / "input" / "robots" / "paper_drone_arm.yaml"), controllers=())
    assert len(calls) > 3000 and sum(calls) > 500, (len(calls), sum(calls))
    assert sum(negations) > 500, (len(negations), sum(negations))
    assert len(orders) > 1000 and sum(orders) > 300, (len(orders), sum(orders))   # ties of size too
    assert min(arithmetic.count(name) for name in ("times", "plus", "minus")) > 1000, len(arithmetic)


ORDERED = [[x * y, x + 1, sp.Float(0.5) * x, sp.Rational(1, 2) * x, x], [y * z, x * z, x * y, 2 * x, -x],
           [sp.sin(x), sp.cos(x), x**2, x * y, sp.Float(1.5)], [x + y, y + z, x + z, d, sp.exp(x)],
           [y, sp.Float(2.5), x], [z, sp.Integer(-3), y, x], [sp.Integer(-3), sp.Float(2.0), x],
           [z, sp.Symbol("y", positive=True), y]]


@pytest.mark.parametrize("args", ORDERED, ids=str)
def test_crafted_orders_are_sympys(args):
    for shuffled in (args, args[::-1], args[1:] + args[:1]):
        assert canonical.ordered(shuffled) == list(sp.ordered(shuffled))
        plain = canonical.number_then_symbols(shuffled)
        assert plain is None or plain == sorted(shuffled, key=sp.default_sort_key)


def _sympys_printing(monkeypatch):
    """The printers as they print through sympy's own methods (the reference)."""
    from talon_robotics.derive.codegen import printing
    monkeypatch.setattr(printing.BranchPrinting, "doprint", CodePrinter.doprint)
    monkeypatch.setattr(printing.BranchPrinting, "_print", Printer._print)
    monkeypatch.setattr(printing.BranchPrinting, "_print_Add", StrPrinter._print_Add)
    monkeypatch.setattr(printing.BranchPrinting, "_as_ordered_terms", Printer._as_ordered_terms)
    monkeypatch.setattr(printing.BranchPrinting, "parenthesize", StrPrinter.parenthesize)
    monkeypatch.setattr(CPrinter, "_print_Mul", C89CodePrinter._print_Mul, raising=False)
    monkeypatch.setattr(PythonPrinter, "_print_Mul", CodePrinter._print_Mul, raising=False)


@pytest.mark.parametrize("path", ["tests/robots/chain3_standard.yaml", "tests/robots_prismatic/rpr_standard.yaml",
                                  "derive/input/robots/paper_drone_arm.yaml"])
def test_the_printed_files_are_sympys(path, monkeypatch):
    """Every file derive writes (C, Python, CasADi; every controller, the flight controller
    and the coupled model of a robot with a platform) is the same text whether the printers
    use their shortcuts or sympy's own doprint, sum, product, term order and parentheses."""
    robot = load_robot(ROOT / path)
    fast = pipeline.run(robot).files
    with monkeypatch.context() as patch:
        _sympys_printing(patch)
        reference = pipeline.run(robot).files
    assert fast.keys() == reference.keys()
    differing = [name for name in fast if fast[name] != reference[name]]
    assert not differing, differing


def test_the_reference_printing_is_sympys_own(monkeypatch):
    """The reference above really replaces the shortcuts (else the comparison is empty)."""
    c, py = CPrinter("arm"), PythonPrinter()
    expr = -x * y / (z + 1) + sp.sqrt(2) * x - 3
    fast = (c.doprint_real(expr), py.doprint_real(expr))
    _sympys_printing(monkeypatch)
    assert CPrinter._print_Mul is C89CodePrinter._print_Mul and CPrinter("arm").doprint.__func__ is CodePrinter.doprint
    assert PythonPrinter()._print.__func__ is Printer._print
    assert (CPrinter("arm").doprint_real(expr), PythonPrinter().doprint_real(expr)) == fast


PRINTED = [-x * y / (z + 1), x / (y * z), 3 * x / (2 * y), -x / y, -sp.Rational(1, 2) * x,
           sp.Mul(z, sp.Pow(sp.Mul(x, y, evaluate=False), -1, evaluate=False), evaluate=False),
           -sp.Mod(x, y), sp.Float(-2.5) * sp.Mod(x, y), sp.Function("f")(x) + y, sp.Catalan * x, y / (x + 1)**2, x**sp.Rational(-3, 2),
           sp.Mul(-1, x + y, evaluate=False) * z, sp.Add(x, sp.Piecewise((y, x > 0), (z, True)), evaluate=False),
           sp.Add(x, sp.Add(y, -z, evaluate=False), evaluate=False), sp.Mul(-1, sp.Mul(x, y, evaluate=False), evaluate=False),
           sp.pi / 2, sp.pi * x, 1 / sp.sqrt(2), sp.E * x, sp.gamma(x) * y, sp.sqrt(x) / y,
           sp.Min(x, y) * z - sp.Max(x, -y), -sp.sin(x)**2 / (1 + sp.cos(x)), -(x - y)**3 * z,
           -2 * x, -sp.Float(0.5) * sp.sin(x), -3 * x**2, -sp.Rational(1, 2) * 2**sp.Rational(1, 3) * x,
           -2 * sp.Piecewise((x, y > 0), (z, True)), -sp.Float(2.5) * y * x * z, 4 * z * y * x,
           sp.Mul(-4, sp.Pow(2, sp.Rational(-1, 2), evaluate=False), evaluate=False)]


@pytest.mark.parametrize("expr", PRINTED, ids=str)
def test_crafted_expressions_print_as_sympy_prints_them(expr, monkeypatch):
    """Products with denominators, signs and powers, a sum holding an unevaluated sum, the C
    printer's named constants (pi / 2 is M_PI_2), an unsupported function and a constant
    sympy declares (which sympy's doprint reports and declares, so the shortcut hands them to
    sympy's): the same text."""
    printers = lambda: [CPrinter("arm"), PythonPrinter(), PythonPrinter(safe_trig=True)]
    fast = [(p.doprint_real(expr), p.doprint_real(-expr)) for p in printers()]
    _sympys_printing(monkeypatch)
    assert [(p.doprint_real(expr), p.doprint_real(-expr)) for p in printers()] == fast


def test_the_laws_and_lowerings_unevaluated_constructions_are_what_evaluation_builds(monkeypatch):
    """The laws and the lowering build Min, Max and inequalities of expressions unevaluated,
    and Piecewise by a shortcut of their evaluation (program.as_built): on every one they
    build for the paper arm with every controller, a prismatic arm's model and a 3-joint
    arm's laws, sympy's evaluation (with no shortcut installed) gives the same expression,
    argument order included.  Most Piecewise take the shortcut, not sympy's evaluation."""
    import contextlib

    from sympy.core.relational import _Inequality
    from sympy.functions.elementary.miscellaneous import MinMaxBase
    from talon_robotics.derive.codegen import program
    bases = (MinMaxBase, _Inequality, sp.Piecewise)
    evaluated = []
    shortcut_of = program._piecewise_rebuilt

    def counted(new):
        def counting(cls, *args, **options):
            evaluated.append(cls)
            return new(cls, *args, **options)
        return shortcut_of(counting)
    monkeypatch.setattr(program, "_piecewise_rebuilt", counted)
    sympys = {base: base.__dict__["__new__"] for base in bases}
    checked = dict.fromkeys(bases, 0)
    as_built = program.as_built

    def compared(base, shortcut):
        def new(cls, *args, **options):
            result = shortcut.__func__(cls, *args, **options)
            installed = {b: b.__dict__["__new__"] for b in bases}
            for b in bases:
                b.__new__ = sympys[b]
            try:
                reference = sympys[base].__func__(cls, *args, **options)
            finally:
                for b in bases:
                    b.__new__ = installed[b]
            assert result == reference and getattr(result, "args", ()) == getattr(reference, "args", ()), result
            checked[base] += 1
            return result
        return staticmethod(new)

    @contextlib.contextmanager
    def as_built_and_compared():
        with as_built():
            shortcuts = {base: base.__dict__["__new__"] for base in bases}
            for base in bases:
                base.__new__ = compared(base, shortcuts[base])
            try:
                yield
            finally:
                for base in bases:
                    base.__new__ = shortcuts[base]
    monkeypatch.setattr(program, "as_built", as_built_and_compared)
    pipeline.derive_all(load_robot(ROOT / "derive" / "input" / "robots" / "paper_arm.yaml"))
    pipeline.derive_all(load_robot(ROOT / "tests" / "robots_prismatic" / "rpr_standard.yaml"), controllers=())
    chain3 = load_robot(ROOT / "tests" / "robots" / "chain3_standard.yaml")
    pipeline._wrapped_laws(chain3, pipeline._symbolic(chain3, None))
    assert checked[MinMaxBase] > 10 and checked[_Inequality] > 150 and checked[sp.Piecewise] > 100, checked
    assert len(evaluated) < checked[sp.Piecewise] / 2, (len(evaluated), checked)
    assert all(base.__dict__["__new__"] is sympys[base] for base in bases)


def _crafted_piecewise():
    from talon_robotics.derive.control.law import IsFinite
    a, b, c, s = sp.symbols("a b c s", real=True)
    finite = sp.And(IsFinite(x), IsFinite(y))
    return [
        [(a, x > 1), (b, True)], [(a, -2 * x + 1 < 0), (b, True)], [(a, y > 2 * x), (b, x * y <= 3), (c, True)],
        [(a, s), (b, True)], [(a, finite), (b, True)], [(a, sp.Or(x > 1, y <= 2 * x)), (b, True)],
        [(a, sp.Or(s, -x < 2)), (b, True)], [(a, x > 1), (b, x > 1), (c, True)],
        [(a, x > 1), (b, x <= 1), (c, True)], [(a, x > 1), (a, y > 2), (c, True)],
        [(sp.Piecewise((a, x > 1), (b, True)), x > 1), (c, True)], [(a, sp.And(s, x > 1)), (b, True)],
        [(a, sp.And(s, -2 * x + 1 < 0)), (b, True)],
        [(a, x > 1), (b, False), (c, True)], [(a, True)], [(a, x > 1)], [(a, x > 1), (b, True), (c, y > 1)],
        [(a, 2 * y - 4 >= 0), (b, -y - 1 > x), (c, True)], [(a, sp.Or(x > 1, x <= 1)), (b, True)],
    ]


@pytest.mark.parametrize("args", _crafted_piecewise(), ids=str)
def test_a_crafted_piecewise_is_built_while_lowering_as_sympy_evaluates_it(args):
    """program.as_built's Piecewise shortcut against sympy's evaluation on crafted
    conditions: the canonical forms it makes itself, and the repeats, contradictions, equal
    neighbours, nested Piecewise and conjunctions of relationals it leaves to sympy."""
    from talon_robotics.derive.codegen import program
    reference = sp.Piecewise(*args)
    with program.as_built():
        built = sp.Piecewise(*args)
    assert built == reference and getattr(built, "args", ()) == getattr(reference, "args", ())


def _sympy_saturation(tau, limit):
    """law.saturate as it was: the Piecewise evaluated, its conditions put in canonical form
    by sympy (asking the assumption system about each)."""
    return sp.Piecewise((limit, sp.Ge(tau, limit, evaluate=False)), (tau, sp.Gt(tau, -limit, evaluate=False)),
                        (-limit, True))


def test_every_saturation_the_laws_build_is_sympys(monkeypatch):
    """law.saturate builds the Piecewise unevaluated, with its conditions in the canonical
    form sympy would give them: on every torque of every law for a 3-joint arm and the paper
    arm, and on torques built to move a number and a negative coefficient across, the same
    expression as sympy's evaluation, argument order included."""
    import contextlib

    from talon_robotics.derive.codegen import program
    from talon_robotics.derive.control import law
    seen = []
    saturate = law.saturate
    monkeypatch.setattr(program, "as_built", contextlib.nullcontext)   # the reference: sympy's evaluation

    def compared(tau, limit):
        result, reference = saturate(tau, limit), _sympy_saturation(tau, limit)
        assert result == reference and result.args == reference.args, tau
        seen.append(tau)
        return result
    monkeypatch.setattr(law, "saturate", compared)
    for path in ("tests/robots/chain3_standard.yaml", "derive/input/robots/paper_arm.yaml"):
        robot = load_robot(ROOT / path)
        pipeline._wrapped_laws(robot, pipeline._symbolic(robot, None))
    limit = sp.Symbol("tau_max", positive=True)
    for tau in (1 - 2 * x, -3 * x + y - sp.Rational(1, 2), sp.Float(0.5) * x + 2, -x, x * y, 2 * sp.sin(x) - 1):
        compared(tau, limit)
    assert len(seen) >= 5 * (3 + 2) + 6


def test_a_canonical_condition_is_sympys_where_sympy_cannot_decide_it():
    """canonical.canonical_condition against sympy's piecewise._canonical_coeff on relationals of
    crafted sides: the same relational, argument order included, wherever sympy leaves it
    undecided; where sympy decides it (the sides cancel, as in 2 L - x >= -x - 1), it is a
    relational of the same truth value."""
    import itertools

    from sympy.functions.elementary.piecewise import _canonical_coeff
    from talon_robotics.derive.canonical import canonical_condition
    limit = sp.Symbol("tau_max", positive=True)
    sides = [1 - 2 * x, -2 * x, 2 * x + 1, -x - 1, x, -y, -2 * y + 3, sp.Integer(3), -sp.Rational(1, 2),
             limit, -limit, 2 * limit - x, x * y - 2, -3 * x * y]
    same = decided = 0
    for lhs, rhs in itertools.permutations(sides, 2):
        if lhs.is_number and rhs.is_number:
            continue
        for relation in (sp.Ge, sp.Gt, sp.Le, sp.Lt):
            given = relation(lhs, rhs, evaluate=False)     # as saturate gives Piecewise its conditions
            ours, sympys = canonical_condition(given), _canonical_coeff(given)
            if isinstance(sympys, sp.logic.boolalg.BooleanAtom):
                point = {x: 0.3, y: -1.7, limit: 2.5}
                assert bool(ours.subs(point)) == bool(sympys), (lhs, rhs, relation)
                decided += 1
            else:
                assert ours == sympys and ours.args == sympys.args, (lhs, rhs, relation)
                same += 1
    assert same > 600 and decided > 0


def test_numbers_are_still_compared_while_the_lowering_builds():
    """sympy's own code compares numbers through the inequality classes (Min and Max against
    their identities, -1 > -oo): those are still decided while program.as_built is on."""
    from talon_robotics.derive.codegen import program
    with program.as_built():
        assert (sp.Integer(-1) > -sp.oo) is sp.true and (sp.pi <= 3) is sp.false
        assert sp.Ge(x, x) != sp.true and (x > y).args == (x, y)
    assert sp.Ge(x, x) is sp.true


@pytest.mark.parametrize("number", [sp.Float(-0.0), sp.Float(0.0), sp.Float(-2.5), sp.Float(3), sp.Float(-1e-300),
                                    sp.Rational(-1, 3), sp.Integer(0), sp.Integer(-7), sp.S.Infinity,
                                    sp.S.NegativeInfinity, sp.S.NaN, sp.Float("-inf")], ids=repr)
def test_a_numbers_sign_is_sympys(number):
    assert canonical._negative(number) == bool(number.is_extended_negative)


F = sp.Float(0.1, 17)
ARITHMETIC = [(x, y), (y, x), (2, x), (0, x), (x, 0), (1, x), (x, 1), (0, 0), (3, 4), (0, sp.Symbol("i", infinite=True)),
              (sp.Integer(0), -x), (-1, x), (sp.Integer(2), x), (x, sp.Rational(3, 7)), (-x, y), (-x, -y), (F, -x),
              (F * x, y), (x, x), (-x, x), (2 * x, 3 * y * z), (x + y, z), (x + y, -x), (sp.Float(1.0), x), (0, x + y),
              (x + y, 0), (2, 2 * x), (F * x + y, F * x), (F, sp.Float(0.2, 17) * x), (F + x, sp.Float(0.2, 17) + y),
              (x * y, -x * y), (x * y, 2 * y * x), (sp.sin(x), y), (x**2, x), (A, B), (w, x)]


@pytest.mark.parametrize("a, b", ARITHMETIC, ids=str)
def test_crafted_products_sums_and_differences_are_sympys(a, b):
    for fast, operator in ((canonical.times, lambda a, b: a * b), (canonical.plus, lambda a, b: a + b),
                           (canonical.minus, lambda a, b: a - b)):
        for left, right in ((a, b), (b, a)):
            result, expected = fast(left, right), operator(left, right)
            assert result == expected and type(result) is type(expected), (fast, left, right)
            assert getattr(result, "args", ()) == getattr(expected, "args", ()), (fast, left, right)
            if getattr(expected, "is_Float", False):
                assert result._prec == expected._prec


def test_the_memoised_free_symbols_are_sympys():
    """program.free_symbols builds a node's set from its arguments' where the node's class
    keeps Basic's definition: on every node of the paper arm's model and controllers (and on
    a Piecewise, booleans and Min, which have their own), it is sympy's."""
    from talon_robotics.derive.codegen import program
    derived = pipeline.derive_all(load_robot(ROOT / "derive" / "input" / "robots" / "paper_arm.yaml"))
    nodes = {node for p in derived.programs + derived.control_programs for expr in p.expressions()
             for node in sp.preorder_traversal(expr)}
    nodes |= {sp.Piecewise((x, y > 0), (z, True)), sp.And(x > 0, y < z), sp.Min(x, y), sp.Lambda(x, x + y)}
    assert len(nodes) > 1000
    wrong = [node for node in nodes if program.free_symbols(node) != node.free_symbols]
    assert not wrong, wrong[:3]



def test_every_memoised_fact_deduction_is_sympys(monkeypatch):
    """canonical.memoised_facts: on every deduction of a 3-joint arm's derivation with every
    controller and of the paper's drone arm (flight controller and coupled model), the
    knowledge base it leaves, the order of its entries included, is the one sympy's
    deduce_all_facts leaves on a copy; most of them are writes replayed from the memo."""
    from sympy.core.facts import FactKB
    memo, replayed, checked = canonical._memoised_deduce_all_facts, [], []

    def compared(kb, facts):
        facts = tuple(facts.items()) if isinstance(facts, dict) else tuple(facts)
        copy = FactKB(kb.rules)
        copy.update(kb)
        canonical._deduce_all_facts(copy, facts)
        replayed.append((frozenset(kb.items()), facts) in canonical._DEDUCTIONS)
        memo(kb, facts)
        assert list(kb.items()) == list(copy.items()), facts
        checked.append(1)
    monkeypatch.setattr(canonical, "_memoised_deduce_all_facts", compared)
    monkeypatch.setattr(canonical, "_DEDUCTIONS", {})
    pipeline.derive_all(load_robot(ROOT / "tests" / "robots" / "chain3_standard.yaml"))
    pipeline.run(load_robot(ROOT / "derive" / "input" / "robots" / "paper_drone_arm.yaml"), controllers=())
    assert FactKB.deduce_all_facts is canonical._deduce_all_facts      # restored after
    assert len(checked) > 2000 and sum(replayed) > 0.9 * len(checked), (len(checked), sum(replayed))


def test_memoised_facts_raise_inconsistent_assumptions_and_restore_sympy_s():
    from sympy.core.facts import FactKB, InconsistentAssumptions
    with canonical.memoised_facts():
        assert FactKB.deduce_all_facts is canonical._memoised_deduce_all_facts
        with canonical.memoised_facts():         # nested: the outer one's
            pass
        assert FactKB.deduce_all_facts is canonical._memoised_deduce_all_facts
        for _ in range(2):                        # a miss, then (were it kept) a hit
            with pytest.raises(InconsistentAssumptions):
                sp.Symbol("inconsistent", positive=True, negative=True)
        assert sp.Symbol("p", positive=True).is_nonnegative and sp.Symbol("q", positive=True).is_nonnegative
    assert FactKB.deduce_all_facts is canonical._deduce_all_facts
