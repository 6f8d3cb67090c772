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
    """A sympy expression over symbols bound in env (name -> SX) as an SX expression."""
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


def casadi_function(name: str, program: Program) -> ca.Function:
    spec = program.spec
    inputs = [ca.SX.sym(a.name, a.size) for a in spec.inputs]
    env = {s.name: inputs[i][k] for i, a in enumerate(spec.inputs) for k, s in enumerate(a.symbols)}
    for symbol, expr in program.temporaries:
        env[symbol.name] = to_casadi(expr, env)
    outputs = []
    for arg, exprs in zip(spec.outputs, program.outputs):
        flat = ca.vertcat(*[to_casadi(sp.sympify(e), env) for e in exprs])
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
