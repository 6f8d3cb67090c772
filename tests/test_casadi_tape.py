"""The CasADi translation built a level at a time (functions._Tape) against the scalar one
it replaces (to_casadi node by node, as derive wrote the .casadi files before): the same
serialised functions, byte for byte, for hand-made expressions of every kind and for real
models (a 3-joint arm; the drone arm's coupled model and flight controller)."""
from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np
import pytest
import sympy as sp
from talon_robotics.derive import pipeline
from talon_robotics.derive.codegen.casadi import functions
from talon_robotics.derive.codegen.program import Argument, FunctionSpec, lower
from talon_robotics.derive.control import flight
from talon_robotics.derive.input.robot import load_robot
from talon_robotics.derive.mechanics.graph import Graph

ROOT = Path(__file__).resolve().parent.parent


def scalar_function(name, program) -> ca.Function:
    """casadi_function as it was: one to_casadi walk per temporary and output."""
    spec = program.spec
    inputs = [ca.SX.sym(a.name, a.size) for a in spec.inputs]
    env = {s.name: inputs[i][k] for i, a in enumerate(spec.inputs) for k, s in enumerate(a.symbols)}
    for symbol, expr in program.temporaries:
        env[symbol.name] = functions.to_casadi(expr, env)
    outputs = []
    for arg, exprs in zip(spec.outputs, program.outputs):
        flat = ca.vertcat(*[functions.to_casadi(sp.sympify(e), env) for e in exprs])
        outputs.append(flat if len(arg.shape) <= 1 else ca.reshape(flat, arg.shape[1], arg.shape[0]).T)
    inputs_named = {a.name for a in spec.inputs}
    return ca.Function(f"{name}_{spec.name}", inputs, outputs, [a.name for a in spec.inputs],
                       [a.name + "_next" * (a.name in inputs_named) for a in spec.outputs])


q = sp.symbols("q0:3", real=True)
EXPRESSIONS = [
    2.5 + q[0] + q[1] * q[2],                      # a sum with a number, a product of two
    -3 * q[0] * q[1] * q[2],                       # a product of four, a number first
    1 / (q[0] ** 2 + 1),                           # powers -1 and 2
    sp.sqrt(q[1] ** 2 + 2) + (q[0] + 3) ** 3,      # powers 1/2 and 3
    (q[0] ** 2 + 1) ** sp.Rational(3, 2) + (q[1] ** 2 + 1) ** -2 + (q[2] ** 2 + 2) ** 0.25,  # the others
    sp.sin(q[0]) * sp.cos(q[1]) + sp.tan(q[2] / 4) + sp.atan(q[0]) + sp.asin(q[1] / 9) + sp.acos(q[2] / 9),
    sp.exp(q[0]) + sp.log(q[1] ** 2 + 1) + sp.tanh(q[2]) + sp.sign(q[0]) * sp.Abs(q[1]),
    sp.Piecewise((q[0], q[1] > 0), (q[2] * 2, sp.And(q[0] <= 1, sp.Not(q[2] >= 0))), (q[1], True)),
    sp.Min(q[0], q[1], q[2]) + sp.Max(q[0], 2 * q[1]) + sp.atan2(q[0], q[1] + 3),
    sp.sin(q[0]) * sp.sin(q[0]) - sp.sin(q[0]) ** 2 + q[0] - q[0] * 1,    # what CasADi simplifies
    q[2],                                          # an input as it is
    sp.Integer(0),                                 # a number alone
    sp.Float(0.1) * q[0] + sp.Float(0.1) * q[1],   # one constant twice
]


def _program():
    arg = Argument("q", (3,), "q", tuple(q))
    out = Argument("out", (len(EXPRESSIONS),), "out", expressions=tuple(EXPRESSIONS))
    return lower(FunctionSpec("every_kind", "every kind of node", (arg,), (out,)), Graph())


def test_every_kind_of_node_translates_as_the_scalar_walk_does():
    program = _program()
    tape, scalar = functions.casadi_function("t", program), scalar_function("t", program)
    assert functions.serialize("t", [tape]) == functions.serialize("t", [scalar])
    point = [0.3, -0.7, 0.45]
    expected = [float(e.subs(dict(zip(q, point)))) for e in EXPRESSIONS]
    np.testing.assert_allclose(np.array(tape(point)).ravel(), expected, rtol=1e-14)


def test_a_swapped_fold_would_be_caught():
    """The comparison is of node structure, not of values: x + y and y + x differ."""
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    one, other = ca.Function("f", [x, y], [x + y]), ca.Function("f", [x, y], [y + x])
    assert functions.serialize("t", [one]) != functions.serialize("t", [other])


def _rendered_both_ways(module, monkeypatch) -> tuple[dict, dict]:
    tape = functions.render(module)
    with monkeypatch.context() as patch:
        patch.setattr(functions, "casadi_function", scalar_function)
        scalar = functions.render(module)
    return tape, scalar


def test_a_three_joint_arm_s_model_file_is_the_scalar_walk_s(monkeypatch):
    robot = load_robot(ROOT / "tests" / "robots" / "chain3_standard.yaml")
    derived = pipeline.derive_all(robot, controllers=[])
    tape, scalar = _rendered_both_ways(pipeline.model_module(robot, derived.programs, derived.base_parameters),
                                       monkeypatch)
    assert tape == scalar


@pytest.mark.parametrize("kind", ["aerial_model", "flight_control"])
def test_the_drone_arm_s_coupled_model_and_flight_controller_files_are_the_scalar_walk_s(kind, monkeypatch):
    robot = load_robot(ROOT / "derive" / "input" / "robots" / "paper_drone_arm.yaml")
    module = (pipeline.aerial_module(robot, pipeline.derive_aerial(robot)) if kind == "aerial_model"
              else flight.flight_module(robot))
    tape, scalar = _rendered_both_ways(module, monkeypatch)
    assert tape == scalar
