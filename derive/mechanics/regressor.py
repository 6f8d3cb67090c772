"""The base-parameter regressor: tau = Y(q, dq, ddq) beta, with beta the base parameters (the
fewest combinations of the inertial parameters that the joint torques depend on), then one
viscous and one Coulomb coefficient per joint.

The route (Gautier & Khalil 1990; Khalil & Dombre 2002, ch. 12):

1. Khalil's grouping is already applied by :class:`Dynamics` (``grouped_bodies``): each
   revolute link keeps 7 grouped parameters (XXR = XX - YY, XY, XZ, YZ, ZZ, MX, MY in its joint
   frame, its own and what its children moved onto it), a prismatic link 4 (MX, MY, MZ, M).
   The inverse dynamics are linear in them, so column k of the grouped regressor is the RNEA
   torque of a body with 1 in slot k and 0 elsewhere, on the same kinematics.
2. The grouped columns that remain linearly dependent (zero columns, e.g. the horizontal
   moments of a link turning about the gravity axis, and combinations near parallel axes)
   are found numerically, Gautier's QR method without pivoting: in the fixed order link 1..n,
   a column in the span of those before it is dropped, so a child's parameter regroups onto
   its ancestors' as in Khalil's rules.  Its coefficients K (dropped = kept K) are solved at
   40 digits, so that they are exact to the last bit of a double and the same on every
   machine.
3. beta = kept + K dropped; through the grouping (linear in the standard parameters) each
   base parameter is a combination of the standard parameters.

Standard parameters of link i: M, the first moments MX, MY, MZ (m c) and the inertia XX..ZZ
about the origin of link frame i, in its axes (the chain's link frame: DH frame i, or the URDF
child link's frame with its fixed children merged); the payload is part of the last link.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace

import mpmath
import numpy as np
import sympy as sp

from ..codegen.program import _needed_definitions
from .chain import Body
from .dynamics import Dynamics, body_in_joint_frame, grouped_bodies
from .graph import Graph
from .spatial import Inertia

#: Khalil's order of the standard parameters of one link.
STANDARD = ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M")
#: The grouped parameters a link keeps (dynamics.grouped_bodies), in Khalil's order; "R":
#: regrouped (its own value plus what its children moved onto it, and later dropped columns).
REVOLUTE_SLOTS = ("XXR", "XYR", "XZR", "YZR", "ZZR", "MXR", "MYR")
PRISMATIC_SLOTS = ("MXR", "MYR", "MZR", "MR")
#: A column whose residual, relative to its norm, after projection on the kept columns is
#: below this is dependent.  Dependent columns leave rounding (<= 1e-15), independent ones of
#: the robots here 0.1 or more (docs/identification.md): the threshold sits deep in the gap.
DEPENDENT = 1e-8
#: Digits of the exact solve for K.
DIGITS = 40
SEED = 11   # random states of the numeric rank: fixed, so that derive is deterministic
#: Where each rotational grouped slot sits in the 3x3 inertia (symmetric).
ROTATIONAL = {"XXR": (0, 0), "XYR": (0, 1), "XZR": (0, 2), "YZR": (1, 2), "ZZR": (2, 2)}


@dataclass(frozen=True)
class BaseParameters:
    """The base set of one chain."""
    names: tuple[str, ...]             # inertial base parameters, then FV1.., FC1..
    values: tuple                      # sympy numbers, for the robot file's parameters
    definitions: tuple[dict, ...]      # per inertial base parameter: standard name -> coefficient
    grouped: int                       # grouped parameters before the numeric elimination
    inertial: int                      # inertial base parameters (p - 2n)
    states: int                        # random states of the numeric rank

    @property
    def count(self) -> int:
        return len(self.names)


def slot_value(I: Inertia, slot: str):
    """A grouped parameter read off a grouped body (in its joint frame)."""
    if slot in ROTATIONAL:
        r, c = ROTATIONAL[slot]
        return I.rot[r][c]
    return I.mass if slot == "MR" else I.h["XYZ".index(slot[1])]


def unit_body(slot: str) -> Inertia:
    """The grouped body with 1 in one slot (XXR: the xx entry of the kept XX - YY)."""
    rot = [[0] * 3 for _ in range(3)]
    h, mass = [0, 0, 0], 0
    if slot == "MR":
        mass = 1
    elif slot[0] == "M":
        h["XYZ".index(slot[1])] = 1
    else:
        r, c = ROTATIONAL[slot]
        rot[r][c] = rot[c][r] = 1
    return Inertia(mass, h, rot)


def grouped_slots(dyn: Dynamics) -> list[tuple[int, str]]:
    return [(i, slot) for i in range(dyn.n)
            for slot in (PRISMATIC_SLOTS if dyn.links[i].prismatic else REVOLUTE_SLOTS)]


def grouped_columns(dyn: Dynamics, dq, ddq) -> list[list]:
    """Per grouped slot, its regressor column (n entries, graph symbols): the torques of the
    unit body of that slot on link i, moved up the chain (zero below link i)."""
    frames = dyn.frame_accelerations(dq, ddq)
    columns = []
    for i, slot in grouped_slots(dyn):
        force = dyn.body_force(unit_body(slot), *frames[i])
        column = [sp.Integer(0)] * dyn.n
        for j, torque in dyn.torques_of_force(i, force).items():
            column[j] = torque
        columns.append(column)
    return columns


class _Evaluator:
    """The graph's definitions that some roots need, evaluated over a batch of states: float64
    arrays, or object arrays of mpmath numbers (DIGITS digits).  A tree walk, no printing: the
    graph is already one CSE, and printing it for lambdify would cost more than evaluating it."""

    def __init__(self, graph: Graph, roots):
        self.definitions = _needed_definitions(graph, roots)

    def __call__(self, inputs, values, exact: bool = False) -> dict:
        self.exact, self.numbers = exact, {}
        env = dict(zip(inputs, values))
        for symbol, expr in self.definitions.items():
            env[symbol] = self._value(expr, env)
        return env

    def value(self, expr, env):
        return self._value(sp.sympify(expr), env)

    def _value(self, expr, env):
        if expr.is_Symbol:
            return env[expr]
        if expr.is_Number:
            return self._number(expr)
        args = [self._value(a, env) for a in expr.args]
        if expr.is_Add:
            return sum(args[1:], args[0])
        if expr.is_Mul:
            product = args[0]
            for a in args[1:]:
                product = product * a
            return product
        if expr.is_Pow and expr.exp.is_Integer:
            return args[0] ** int(expr.exp)
        if isinstance(expr, (sp.sin, sp.cos)):
            function = getattr(mpmath, type(expr).__name__) if self.exact else getattr(np, type(expr).__name__)
            return np.vectorize(function, otypes=[object])(args[0]) if self.exact else function(args[0])
        raise TypeError(f"the regressor's evaluator has no rule for {type(expr).__name__}")

    def _number(self, number):
        if number not in self.numbers:
            self.numbers[number] = mpmath.mpf(number.evalf(DIGITS)) if self.exact else float(number)
        return self.numbers[number]


def random_states(dyn: Dynamics, count: int, rng) -> np.ndarray:
    """(count, 3n): q (revolute: an angle in [-pi, pi]; prismatic: [-1, 1] m), dq, ddq."""
    n = dyn.n
    reach = np.array([1.0 if link.prismatic else math.pi for link in dyn.links])
    q = rng.uniform(-1, 1, (count, n)) * reach
    return np.hstack([q, rng.uniform(-1, 1, (count, 2 * n))])


def stacked(evaluate: _Evaluator, inputs, columns, states: np.ndarray, n: int, exact: bool = False) -> np.ndarray:
    """The grouped regressor stacked over states (rows: state-major, joint-minor); float64,
    or objects (mpmath numbers) if exact."""
    values = np.vectorize(lambda x: mpmath.mpf(float(x)), otypes=[object])(states) if exact else states
    env = evaluate(inputs, list(values.T), exact)
    W = np.empty((len(states), n, len(columns)), dtype=object if exact else float)
    for k, column in enumerate(columns):
        for j, entry in enumerate(column):
            W[:, j, k] = np.broadcast_to(np.asarray(evaluate.value(entry, env), dtype=W.dtype), len(states))
    return W.reshape(-1, len(columns))


def independent_in_order(W: np.ndarray) -> list[int]:
    """Gautier's QR without pivoting: the indices of the columns of W that are not in the span
    of the columns kept before them, in order; columns scaled to unit norm first (their units
    differ), an all-but-zero column (1e-12 of the largest) never kept."""
    norms = np.linalg.norm(W, axis=0)
    scale = norms.max()
    basis, kept = [], []
    for k in range(W.shape[1]):
        if norms[k] <= 1e-12 * scale:
            continue
        residual = W[:, k] / norms[k]
        for _ in range(2):      # twice is enough (Kahan, Parlett)
            for b in basis:
                residual -= (b @ residual) * b
        size = np.linalg.norm(residual)
        if size > DEPENDENT:
            basis.append(residual / size)
            kept.append(k)
    return kept


def exact_coefficients(evaluate: _Evaluator, inputs, columns, states, n: int, kept: list[int],
                       dropped: list[int]) -> list[list]:
    """K with dropped column d = sum_k K[d][k] kept column k: the columns evaluated and solved
    at DIGITS digits, on a square system of rows chosen in order (independent in double
    precision)."""
    with mpmath.workdps(DIGITS):
        W = stacked(evaluate, inputs, columns, states, n, exact=True)
        chosen = independent_in_order(W[:, kept].astype(float).T)
        if len(chosen) < len(kept):
            raise ValueError("too few states for the exact solve of the base parameters")
        A = mpmath.matrix([[W[r, k] for k in kept] for r in chosen])
        solutions = []
        for d in dropped:
            x = mpmath.lu_solve(A, mpmath.matrix([W[r, d] for r in chosen]))
            solutions.append([sp.Float(mpmath.nstr(x[k], 17, min_fixed=-1, max_fixed=-1), 17)
                              if abs(x[k]) > mpmath.mpf(10) ** (-25) else sp.Integer(0)
                              for k in range(len(kept))])
        return solutions


def symbolic_grouping(dyn: Dynamics) -> tuple[list, list[sp.Symbol]]:
    """Every grouped slot (grouped_slots' order) as a linear form of the standard parameters:
    the chain's bodies replaced by symbols XXi..Mi, grouped as the dynamics group them (on
    dyn's links: the grouping reads only their constant transforms, not the bodies)."""
    symbols, bodies = [], []
    for i, joint in enumerate(dyn.chain.joints):
        s = dict(zip(STANDARD, sp.symbols(" ".join(f"{p}{i + 1}" for p in STANDARD), real=True)))
        symbols += list(s.values())
        inertia = ((s["XX"], s["XY"], s["XZ"]), (s["XY"], s["YY"], s["YZ"]), (s["XZ"], s["YZ"], s["ZZ"]))
        bodies.append(body_in_joint_frame(replace(joint, body=Body(s["M"], (s["MX"], s["MY"], s["MZ"]), inertia))))
    grouped, _ = grouped_bodies(bodies, dyn.links)
    forms = [sp.expand(slot_value(grouped[i], slot)) for i, slot in grouped_slots(dyn)]
    return forms, symbols


def definition(form, symbols) -> dict:
    """{standard name: coefficient} of a linear form, in the symbols' order, zeros left out."""
    coefficients = form.as_coefficients_dict()
    return {s.name: float(coefficients[s]) for s in symbols if coefficients.get(s, 0) != 0}


def base_parameters(dyn: Dynamics, columns: list[list], q, dq, ddq) -> tuple[list[int], BaseParameters]:
    """The kept grouped columns and the base set (names, values, definitions)."""
    n, slots = dyn.n, grouped_slots(dyn)
    inputs = [*q, *dq, *ddq]
    evaluate = _Evaluator(dyn.g, [e for column in columns for e in column])
    states = random_states(dyn, 4 * len(slots) // n + 10, np.random.default_rng(SEED))
    kept = independent_in_order(stacked(evaluate, inputs, columns, states, n))
    dropped = [k for k in range(len(slots)) if k not in kept]
    nonzero = [d for d in dropped if any(e != 0 for e in columns[d])]
    K = exact_coefficients(evaluate, inputs, columns, states[:len(kept) // n + 3], n, kept, nonzero) \
        if nonzero else []
    grouped_values = [slot_value(dyn.grouped[i], slot) for i, slot in slots]
    forms, symbols = symbolic_grouping(dyn)
    values, forms_out = [grouped_values[k] for k in kept], [forms[k] for k in kept]
    for d, coefficients in zip(nonzero, K):
        for position, c in enumerate(coefficients):
            values[position] += c * grouped_values[d]
            forms_out[position] += c * forms[d]
    names = [f"{slots[k][1]}{slots[k][0] + 1}" for k in kept]
    friction = [j.viscous for j in dyn.chain.joints] + [j.coulomb for j in dyn.chain.joints]
    base = BaseParameters(
        tuple(names + [f"FV{i + 1}" for i in range(n)] + [f"FC{i + 1}" for i in range(n)]),
        tuple(sp.Float(sp.N(v, 30), 17) if v != 0 else sp.Integer(0) for v in values) + tuple(friction),
        tuple(definition(sp.expand(f), symbols) for f in forms_out), len(slots), len(kept), len(states))
    return kept, base


def regressor_rows(dyn: Dynamics, columns: list[list], kept: list[int], dq) -> list[list]:
    """Y (n x p): the kept grouped columns, then viscous (dq_i) and Coulomb (sign dq_i)
    columns, one per joint."""
    n = dyn.n
    rows = []
    for j in range(n):
        viscous = [dq[j] if i == j else 0 for i in range(n)]
        coulomb = [sp.sign(dq[j]) if i == j else 0 for i in range(n)]
        rows.append([columns[k][j] for k in kept] + viscous + coulomb)
    return rows


def describe(base: BaseParameters) -> list[str]:
    """One line per base parameter: beta[k] NAME = a XX1 + b M2 ... (friction: its own)."""
    lines = []
    for k, name in enumerate(base.names):
        if k < base.inertial:
            terms = " ".join(f"{'+' if c >= 0 else '-'} {_coefficient(abs(c))}{s}"
                             for s, c in base.definitions[k].items())
            lines.append(f"beta[{k}] {name} = {terms.lstrip('+ ')};")
        else:
            kind = "viscous" if name.startswith("FV") else "Coulomb"
            lines.append(f"beta[{k}] {name}: {kind} friction of joint {name[2:]};")
    return lines


def _coefficient(c: float) -> str:
    return "" if c == 1 else f"{c:.12g} "


CONVENTION = ("tau = regressor(q, dq, ddq) @ base_parameters(). Standard parameters of link i "
              "(1-based): M, MX, MY, MZ (m c) and XX, XY, XZ, YY, YZ, ZZ (inertia about the origin of "
              "link frame i, in its axes); the payload is part of the last link. A base parameter's name "
              "is the grouped parameter it keeps (R: regrouped), in the axes of joint frame i (z the "
              "joint axis); FV, FC: viscous and Coulomb friction.")


def base_parameters_json(robot: str, base: BaseParameters) -> str:
    """<robot>_base_parameters.json: every base parameter, its value and its definition."""
    entries = []
    for k, (name, value) in enumerate(zip(base.names, base.values)):
        entry = {"index": k, "name": name, "value": float(value)}
        if k < base.inertial:
            entry["definition"] = base.definitions[k]
        entries.append(entry)
    document = {"robot": robot, "convention": CONVENTION,
                "count": {"total": base.count, "inertial": base.inertial, "friction": base.count - base.inertial,
                          "grouped": base.grouped, "standard": len(STANDARD) * (base.count - base.inertial) // 2},
                "numeric_rank_states": base.states, "base_parameters": entries}
    return json.dumps(document, indent=1) + "\n"
