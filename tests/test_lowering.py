"""The lowering's statement order: the sines and cosines of the inputs come first (with what
they need), every statement still after what it reads, and the program's values unchanged."""
from __future__ import annotations

import math
import re
from pathlib import Path

import sympy as sp
from talon_robotics.derive.codegen.program import Argument, FunctionSpec, lower
from talon_robotics.derive.mechanics.graph import Graph

ROOT = Path(__file__).resolve().parent.parent
q = sp.symbols("q0:3", real=True)
dq = sp.symbols("dq0:3", real=True)


def _recursion_like(graph: Graph):
    """A chain in which each link's trig is first needed after the previous link's maths,
    as in a Newton-Euler recursion; the trig is bound up front, as joint_trig binds it, and one
    angle carries an offset the CSE names (it is used outside the trig too)."""
    shifted = q[2] + sp.Rational(1, 3)
    c0 = graph.let(sp.cos(q[0]))
    s1, c1 = graph.let(sp.sin(q[1])), graph.let(sp.cos(q[1]))
    s2, c2 = graph.let(sp.sin(shifted)), graph.let(sp.cos(shifted))
    w = graph.let(dq[0] * c0)
    w = graph.let(w * w + dq[1] * s1 + 2 * w)
    w = graph.let(w * c1 - dq[2] * s2 + w * w)
    torque = graph.let(w * c2 + s1 * w * dq[0] + shifted * w)
    return [w, torque]


def _evaluate(program, values: dict) -> list[float]:
    env = dict(values)
    for symbol, expr in program.temporaries:
        env[symbol] = float(sp.sympify(expr).subs(env))
    return [float(sp.sympify(e).subs(env)) for out in program.outputs for e in out]


def test_input_trig_comes_first_and_the_values_are_unchanged():
    graph = Graph()
    outputs = _recursion_like(graph)
    spec = FunctionSpec("f", "doc", (Argument("q", (3,), "in", q), Argument("dq", (3,), "in", dq)),
                        (Argument("out", (2,), "out", expressions=tuple(outputs)),))
    program = lower(spec, graph)
    kinds = [isinstance(e, (sp.sin, sp.cos)) for _, e in program.temporaries]
    trig = sum(kinds)
    assert trig == 5            # cos q0, sin and cos of q1 and of q2 + 1/3
    first_other = kinds.index(False)
    # before the last trig statement only trig statements and what they read (the offset angle)
    head = program.temporaries[:max(i for i, k in enumerate(kinds) if k) + 1]
    for symbol, expr in head:
        assert sp.sympify(expr).free_symbols <= set(q) | {s for s, _ in head}, (symbol, expr)
    assert first_other < len(head)   # the offset angle q2 + 1/3 is hoisted with its trig
    defined = set(q) | set(dq)
    for symbol, expr in program.temporaries:       # still a valid order
        assert sp.sympify(expr).free_symbols <= defined, (symbol, expr)
        defined.add(symbol)
    values = {s: v for s, v in zip(q + dq, (0.3, -1.2, 2.5, 0.7, -0.4, 1.1))}
    lowered, expected = _evaluate(program, values), _expected(values)
    assert all(math.isclose(a, b, rel_tol=1e-12) for a, b in zip(lowered, expected)), (lowered, expected)


def _expected(v) -> list[float]:
    """The chain of _recursion_like, computed directly."""
    c0, s1, c1 = math.cos(v[q[0]]), math.sin(v[q[1]]), math.cos(v[q[1]])
    shifted = v[q[2]] + 1 / 3
    w = v[dq[0]] * c0
    w = w * w + v[dq[1]] * s1 + 2 * w
    w = w * c1 - v[dq[2]] * math.sin(shifted) + w * w
    return [w, w * math.cos(shifted) + s1 * w * v[dq[0]] + shifted * w]


def test_the_generated_models_compute_the_joint_trig_before_the_recursion():
    """In the checked-in inverse dynamics of every embedded arm, every sin and cos of a joint
    angle is computed before the first statement of the recursion."""
    for path in sorted((ROOT / "generated").glob("*/*_model.c")):
        text = path.read_text()
        body = re.search(r"_inverse_dynamics\(const \w+ \*q,.*?\n\{\n(.*?)\n\}", text, re.DOTALL).group(1)
        temporaries = [line for line in body.splitlines() if re.match(r"\s+const \w+ t\d+ = ", line)]
        trig = [i for i, line in enumerate(temporaries) if re.search(r"_(SIN|COS)\(q\d+\);$", line)]
        assert trig, path
        assert trig == list(range(len(trig))), path


def test_the_fast_renaming_equals_xreplace(monkeypatch):
    """The lowering renames without sympy's re-evaluation of sums and products
    (program._Renaming): on every expression of a 3-joint arm's model and controllers, and of a
    prismatic robot's model, it must give what xreplace gives, argument order included (sympy's
    == compares the arguments in order), aliases (t = u, which go through xreplace) included."""
    from talon_robotics.derive.codegen import program
    from talon_robotics.derive.input.robot import load_robot
    from talon_robotics.derive.pipeline import derive_all
    fast, checked = program._Renaming.__call__, []

    def both(self, expr):
        result = fast(self, expr)
        expected = expr.xreplace(self.rename)
        assert result == expected and result.args == expected.args, (expr, result, expected)
        checked.append(bool(self.aliased))
        return result
    monkeypatch.setattr(program._Renaming, "__call__", both)
    derive_all(load_robot(ROOT / "tests" / "robots" / "chain3_standard.yaml"))
    derive_all(load_robot(ROOT / "tests" / "robots_prismatic" / "stanford_modified.yaml"), controllers=())
    assert len(checked) > 1000 and any(checked), (len(checked), sum(checked))


def test_the_printers_order_of_terms_is_sympys():
    """canonical.ordered_terms reimplements sympy's as_ordered_terms (cheaper coefficients):
    on every sum of a 3-joint arm's model and controllers it must give sympy's order."""
    from talon_robotics.derive.canonical import ordered_terms
    from talon_robotics.derive.input.robot import load_robot
    from talon_robotics.derive.pipeline import derive_all
    derived = derive_all(load_robot(ROOT / "tests" / "robots" / "chain3_standard.yaml"))
    sums = {node for program in derived.programs + derived.control_programs
            for expr in program.expressions() for node in sp.preorder_traversal(expr) if node.is_Add}
    x, y = sp.symbols("x y", real=True)
    sums |= {1 - x, x - 1, sp.Float(0.5) - 2 * x * y, x**2 + x + 1, sp.sqrt(2) * x + x + y}
    assert len(sums) > 300
    wrong = [s for s in sums if ordered_terms(s) != tuple(s.as_ordered_terms())]
    assert not wrong, wrong[:3]


def test_the_cse_is_sympys(monkeypatch):
    """derive/codegen/cse.py rewrites sympy's tree_cse with shortcuts: on every function of a
    3-joint arm with every controller, of a prismatic arm and of the paper's drone arm (its
    flight controller and coupled model too), and on sums built to tempt the shortcuts (like
    terms and numeric bases that only appear once subexpressions are named), it must return
    what sp.cse(..., order="canonical") returns, argument order included."""
    from talon_robotics.derive import pipeline
    from talon_robotics.derive.codegen import cse as ours
    from talon_robotics.derive.codegen import program
    from talon_robotics.derive.input.robot import load_robot
    calls = []

    def both(exprs, symbols):
        names = [f"_c{k}" for k in range(100000)]
        expected = sp.cse(exprs, symbols=(sp.Symbol(n, real=True) for n in names), order="canonical")
        result = ours.cse(exprs, (sp.Symbol(n, real=True) for n in names))
        assert [r for r, _ in result[0]] == [r for r, _ in expected[0]]
        for got, want in zip([e for _, e in result[0]] + result[1], [e for _, e in expected[0]] + expected[1]):
            assert got == want and got.args == want.args, (got, want)
        calls.append(len(exprs))
        return ours.cse(exprs, symbols)
    monkeypatch.setattr(program, "cse", both)
    x, y, z, w = sp.symbols("x y z w", real=True)
    # -(x + y) z and 2 (x + y) z are not like terms until x + y is named (and -x - y is
    # named as minus it): then they merge, as sympy's evaluation merges them
    both([w + (-x - y) * z + sp.Mul(2, z, x + y), (x + y) * w, sp.exp(x + y) * sp.exp(z) * w + w,
          sp.exp(x + y) * z, sp.exp(z) * y, sp.sqrt(2) * sp.sqrt(x + 3) * w + w, sp.sqrt(x + 3) * z],
         iter(sp.numbered_symbols("_c", real=True)))
    pipeline.derive_all(load_robot(ROOT / "tests" / "robots" / "chain3_standard.yaml"))
    pipeline.derive_all(load_robot(ROOT / "tests" / "robots_prismatic" / "stanford_modified.yaml"), controllers=())
    pipeline.run(load_robot(ROOT / "derive" / "input" / "robots" / "paper_drone_arm.yaml"), controllers=())
    assert len(calls) > 30, calls
