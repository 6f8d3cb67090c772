"""The same model as CasADi SX Functions, built from the lowered Programs (so CasADi sees the
same expressions as the C and the Python), plus derivatives: Jacobians of forward and inverse
dynamics and the linearisation (A, B) of the forward dynamics."""
from __future__ import annotations

import os

import casadi as ca
import sympy as sp

from ..module import Module
from ..program import Program

_UNARY = {sp.sin: ca.sin, sp.cos: ca.cos, sp.tan: ca.tan, sp.asin: ca.asin, sp.acos: ca.acos,
          sp.atan: ca.atan, sp.exp: ca.exp, sp.log: ca.log, sp.tanh: ca.tanh, sp.sign: ca.sign,
          sp.Abs: ca.fabs}


_NARY = {sp.Min: ca.fmin, sp.Max: ca.fmax, sp.And: ca.logic_and, sp.Or: ca.logic_or}
_RELATIONAL = {sp.StrictGreaterThan: lambda a, b: a > b, sp.StrictLessThan: lambda a, b: a < b,
               sp.GreaterThan: lambda a, b: a >= b, sp.LessThan: lambda a, b: a <= b,
               sp.Equality: lambda a, b: a == b, sp.Unequality: lambda a, b: a != b}


def to_casadi(expr, env: dict):
    """A sympy expression over symbols bound in env (name -> SX) as an SX expression, node
    by node (_Tape builds whole functions a level at a time, and uses this for the nodes it
    does not batch; tests/test_casadi_tape.py holds the two to the same SX graph)."""
    if expr.is_Symbol:
        return env[expr.name]
    if expr.is_Number:
        return float(expr)
    if expr is sp.true or expr is sp.false:
        return 1.0 if expr is sp.true else 0.0
    if isinstance(expr, sp.Piecewise):
        *cases, (last, _) = expr.args
        result = to_casadi(last, env)
        for value, condition in reversed(cases):
            result = ca.if_else(to_casadi(condition, env), to_casadi(value, env), result)
        return result
    args = [to_casadi(a, env) for a in expr.args]
    # sums and products are most nodes, so tested first.  Each SX operation from Python costs
    # tens of microseconds; sum1 and mtimes are the same left folds in one call (for two
    # factors, a * b is the cheaper call)
    if expr.is_Add:
        return ca.sum1(ca.vertcat(*args))
    if expr.is_Mul:
        return ca.mtimes(args) if len(args) > 2 else args[0] * args[1]
    if type(expr).__name__ == "IsFinite":     # x == x rules out NaN, |x| < inf rules out inf
        return ca.logic_and(args[0] == args[0], ca.fabs(args[0]) < float("inf"))
    for kind, combine in _NARY.items():
        if isinstance(expr, kind):
            result = args[0]
            for a in args[1:]:
                result = combine(result, a)
            return result
    for kind, compare in _RELATIONAL.items():
        if isinstance(expr, kind):
            return compare(*args)
    if expr.is_Pow:
        base, exponent = args
        if expr.exp == -1:
            return 1 / base
        if expr.exp == sp.Rational(1, 2):
            return ca.sqrt(base)
        if expr.exp.is_Integer and expr.exp > 0:
            result = base
            for _ in range(int(expr.exp) - 1):
                result = result * base
            return result
        return base ** exponent
    if isinstance(expr, sp.Not):
        return ca.logic_not(args[0])
    if isinstance(expr, sp.atan2):
        return ca.atan2(*args)
    for kind, function in _UNARY.items():
        if isinstance(expr, kind):
            return function(*args)
    raise TypeError(f"no CasADi translation for {type(expr).__name__}")


class _Tape:
    """One function's expressions as CasADi SX, built a level at a time.

    Each SX operation called from Python costs tens of microseconds, most of it SWIG's
    argument conversion, whatever the size of its operands; on vectors CasADi applies the
    operation element by element, making each element exactly the node the scalar operation
    makes (its simplifications look at the operands only).  So the expressions are taken
    apart into binary sums, binary products, reciprocals and unary functions (a sum or a
    product of several terms as to_casadi's left fold), every node is given its level (one
    more than its operands'), and each level's operations of one kind are one vector
    operation on operands gathered from V, the vector of every value so far.  Any other
    node (a power that is not -1, 1/2 or a positive integer, Piecewise, Min, a comparison
    ...) goes through to_casadi once its symbols' values are known.  The SX graph is the
    one to_casadi builds, node for node, so the serialised functions are the same bytes."""

    def __init__(self, inputs: list, names: list[str]):
        self.slot = {name: k for k, name in enumerate(names)}   # a symbol's value's node
        self.level = [0] * len(names)
        self.nodes = []          # (slot, kind, operand slots, tag) of every other node
        self.start = ca.vertcat(*inputs)
        self._constant_slot: dict[float, int] = {}

    def _node(self, kind, operands, tag=None) -> int:
        slot = len(self.level)
        self.nodes.append((slot, kind, operands, tag))
        self.level.append(1 + max((self.level[k] for k in operands), default=-1))   # a leaf: 0
        return slot

    def _constant(self, value: float) -> int:
        if value not in self._constant_slot:      # one slot per value: CasADi shares it too
            self._constant_slot[value] = self._node("constant", (), value)
        return self._constant_slot[value]

    def bind(self, name: str, slot: int) -> None:
        self.slot[name] = slot

    def add(self, expr) -> int:
        """The slot of expr's value (a sympy expression over bound symbols)."""
        if expr.is_Symbol:
            return self.slot[expr.name]
        if expr.is_Number:
            return self._constant(float(expr))
        if expr is sp.true or expr is sp.false:
            return self._constant(1.0 if expr is sp.true else 0.0)
        if expr.is_Add or expr.is_Mul:
            operands = [self.add(a) for a in expr.args]
            kind = "+" if expr.is_Add else "*"
            result = operands[0]
            for b in operands[1:]:
                result = self._node(kind, (result, b))
            return result
        if expr.is_Pow and (expr.exp == -1 or expr.exp == sp.S.Half or expr.exp.is_Integer and expr.exp > 0):
            base = self.add(expr.base)
            if expr.exp == -1:
                return self._node("1/", (base,))
            if expr.exp == sp.S.Half:
                return self._node(ca.sqrt, (base,))
            result = base
            for _ in range(int(expr.exp) - 1):
                result = self._node("*", (result, base))
            return result
        function = _UNARY.get(type(expr))
        if function is not None:
            return self._node(function, (self.add(expr.args[0]),))
        symbols = sorted(expr.free_symbols, key=lambda s: s.name)
        return self._node("expression", tuple(self.slot[s.name] for s in symbols), (expr, symbols))

    def values(self):
        """V: every slot's SX value, a column (filled level by level, in place)."""
        V = ca.vertcat(self.start, ca.SX.zeros(len(self.level) - self.start.numel()))
        by_level: dict[int, dict] = {}
        for slot, kind, operands, tag in self.nodes:
            by_level.setdefault(self.level[slot], {}).setdefault(kind, []).append((slot, operands, tag))
        for level in sorted(by_level):
            for kind, group in by_level[level].items():
                V[[slot for slot, _, _ in group]] = self._evaluate(kind, group, V)
        return V

    @staticmethod
    def _evaluate(kind, group, V):
        def gathered(k):
            return V[[operands[k] for _, operands, _ in group]]
        if kind == "constant":
            return ca.SX(ca.DM([tag for _, _, tag in group]))
        if kind == "+":
            return gathered(0) + gathered(1)
        if kind == "*":
            return gathered(0) * gathered(1)
        if kind == "1/":
            return 1 / gathered(0)
        if kind == "expression":
            results = []
            for _, operands, (expr, symbols) in group:
                env = {s.name: V[k] for s, k in zip(symbols, operands)}
                results.append(to_casadi(expr, env))
            return ca.vertcat(*results)
        return kind(gathered(0))


def casadi_function(name: str, program: Program) -> ca.Function:
    spec = program.spec
    inputs = [ca.SX.sym(a.name, a.size) for a in spec.inputs]
    tape = _Tape(inputs, [s.name for a in spec.inputs for s in a.symbols])
    for symbol, expr in program.temporaries:
        tape.bind(symbol.name, tape.add(expr))
    slots = [[tape.add(sp.sympify(e)) for e in exprs] for exprs in program.outputs]
    V = tape.values()
    outputs = []
    for arg, output in zip(spec.outputs, slots):
        flat = V[output]
        # row-major flat -> CasADi's column-major matrix
        outputs.append(flat if len(arg.shape) <= 1 else ca.reshape(flat, arg.shape[1], arg.shape[0]).T)
    # an output updating an input in place (a controller's state) is "<name>_next": CasADi's
    # names are unique across inputs and outputs
    inputs_named = {a.name for a in spec.inputs}
    return ca.Function(f"{name}_{spec.name}", inputs, outputs, [a.name for a in spec.inputs],
                       [a.name + "_next" * (a.name in inputs_named) for a in spec.outputs])


def dynamics_jacobians(name: str, fd: ca.Function, inverse: ca.Function):
    """Jacobians of forward and inverse dynamics with respect to each input, named after the
    inputs (q, dq, tau / ddq for the model; q, v, tau / a for the aerial model, where the
    derivative in q is taken in the quaternion's four components as they are).  Returns them
    with the symbols (q, dq, tau) and the forward dynamics on them, for the linearisation:
    one set of symbols, which the serialiser shares between the functions."""
    q, dq, u = (ca.SX.sym(fd.name_in(k), fd.size1_in(k)) for k in range(3))
    result = "ddq" if fd.name_in(1) == "dq" else "a"
    ddq = fd(q, dq, u)
    fd_jac = ca.Function(f"{name}_forward_dynamics_jacobians", [q, dq, u],
                         [ca.jacobian(ddq, q), ca.jacobian(ddq, dq), ca.jacobian(ddq, u)],
                         [fd.name_in(k) for k in range(3)], [f"d_{result}_d_{fd.name_in(k)}" for k in range(3)])
    acc = ca.SX.sym(inverse.name_in(2), inverse.size1_in(2))
    tau = inverse(q, dq, acc)
    id_jac = ca.Function(f"{name}_inverse_dynamics_jacobians", [q, dq, acc],
                         [ca.jacobian(tau, q), ca.jacobian(tau, dq), ca.jacobian(tau, acc)],
                         [inverse.name_in(k) for k in range(3)], [f"d_tau_d_{inverse.name_in(k)}" for k in range(3)])
    return [fd_jac, id_jac], (q, dq, u, ddq)


def derivative_functions(name: str, fd: ca.Function, inverse: ca.Function) -> list[ca.Function]:
    """The dynamics' Jacobians and the linearisation of d/dt [q; dq] = [dq; FD(q, dq, tau)]."""
    jacobians, (q, dq, u, ddq) = dynamics_jacobians(name, fd, inverse)
    x = ca.vertcat(q, dq)
    xdot = ca.vertcat(dq, ddq)
    linear = ca.Function(f"{name}_linearization", [q, dq, u],
                         [ca.jacobian(xdot, x), ca.jacobian(xdot, u)],
                         ["q", "dq", "tau"], ["A", "B"])
    return jacobians + [linear]


def model_functions(name: str, programs: list[Program], linearization: bool = True) -> list[ca.Function]:
    """The functions, the dynamics' Jacobians and (a fixed base: d/dt [q; dq] = [dq; ddq])
    the linearisation; a floating base has none, its dq/dt is not v."""
    functions = {p.spec.name: casadi_function(name, p) for p in programs}
    fd, inverse = functions["forward_dynamics"], functions["inverse_dynamics"]
    extra = derivative_functions(name, fd, inverse) if linearization else dynamics_jacobians(name, fd, inverse)[0]
    return list(functions.values()) + extra


def serialize(name: str, functions: list[ca.Function]) -> str:
    """The robot name, then the functions (CasADi serialisation, loadable without sympy)."""
    serializer = ca.StringSerializer()
    serializer.pack(name)
    serializer.pack(functions)
    return serializer.encode()


def load(path: str | os.PathLike[str]) -> dict[str, ca.Function]:
    """Functions saved by `derive` (<name>_model.casadi), keyed by their short name
    ("mass_matrix", "linearization", ...)."""
    with open(path) as handle:
        deserializer = ca.StringDeserializer(handle.read())
    name = deserializer.unpack()
    return {f.name()[len(name) + 1:]: f for f in deserializer.unpack()}


def render(module: Module) -> dict[str, str]:
    """The CasADi file of a model module (<name>_model.casadi, <name>_aerial_model.casadi) or
    of the flight controller (<name>_flight_control.casadi: its functions as they are, a
    struct argument a flat vector of its fields in order); the arm's controllers have none."""
    if module.kind == "flight_control":
        functions = [casadi_function(module.prefix, p) for p in module.programs]
        return {f"{module.base}.casadi": serialize(module.prefix, functions)}
    functions = model_functions(module.prefix, list(module.programs), linearization=module.kind == "model")
    return {f"{module.base}.casadi": serialize(module.prefix, functions)}
