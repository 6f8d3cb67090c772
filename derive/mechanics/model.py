"""The model API as function specs: what `derive` generates for every robot."""
from __future__ import annotations

import sympy as sp

from ..codegen.program import Argument, FunctionSpec
from .chain import Chain
from .dynamics import Dynamics
from .graph import Graph
from .kinematics import end_effector_pose, jacobian, joint_symbols
from .planar_ik import is_planar_2r, planar_2r_inverse_kinematics
from .regressor import (
    BaseParameters,
    base_parameters,
    describe,
    grouped_columns,
    regressor_rows,
)


def _flat(matrix) -> tuple:
    return tuple(x for row in matrix for x in row)


def model_specs(chain: Chain, graph: Graph) -> list[FunctionSpec]:
    return model_and_base(chain, graph)[0]


def model_and_base(chain: Chain, graph: Graph, dyn: Dynamics | None = None) -> tuple[list[FunctionSpec], BaseParameters]:
    """The model's specs and the base parameters its regressor is written in; dyn: the chain's
    Dynamics on this graph at joint_symbols(n, "q"), if the caller has made it (the controllers
    reuse what the model derived)."""
    dyn = dyn or Dynamics(graph, chain, joint_symbols(chain.dof, "q"))
    specs = dynamics_specs(chain, graph, dyn)      # first: the graph numbers their intermediates first
    identification, base = identification_specs(dyn)
    return specs + identification, base


def _arguments(n: int) -> tuple[Argument, Argument, Argument, Argument]:
    q, dq, ddq, tau = (joint_symbols(n, name) for name in ("q", "dq", "ddq", "tau"))
    return (Argument("q", (n,), "joint angles [rad]", tuple(q)),
            Argument("dq", (n,), "joint velocities [rad/s]", tuple(dq)),
            Argument("ddq", (n,), "joint accelerations [rad/s^2]", tuple(ddq)),
            Argument("tau", (n,), "joint torques [N m]", tuple(tau)))


def dynamics_specs(chain: Chain, graph: Graph, dyn: Dynamics) -> list[FunctionSpec]:
    """The model's specs before the identification's (model_and_base): dynamics, kinematics
    and a planar 2R arm's inverse kinematics; dyn on this graph at joint_symbols(n, "q")."""
    return shared_specs(chain, graph, dyn) + model_only_specs(chain, graph, dyn)


def shared_specs(chain: Chain, graph: Graph, dyn: Dynamics) -> list[FunctionSpec]:
    """The model's first specs, M(q), C(q, dq) and G(q): the graph numbers their
    intermediates first.  The laws are built on a graph that holds these (the gains read M
    and G) and none of model_only_specs' (derive builds those in the model's stage, on a
    copy of the graph: pipeline._identified)."""
    n = chain.dof
    arg_q, arg_dq, _, _ = _arguments(n)
    dq = arg_dq.symbols
    return [
        FunctionSpec("mass_matrix", "Joint-space mass matrix M(q), symmetric positive definite.",
                     (arg_q,), _out("M(q) [kg m^2], row-major", (n, n), _flat(dyn.mass_matrix()))),
        FunctionSpec("coriolis_matrix", "Coriolis matrix C(q, dq) in the Christoffel form "
                     "(dM/dt - 2C is skew-symmetric).", (arg_q, arg_dq),
                     _out("C(q, dq) [kg m^2/s], row-major", (n, n), _flat(dyn.coriolis_matrix(dq)))),
        FunctionSpec("gravity_torque", "Gravity torque G(q) = dV/dq.", (arg_q,),
                     _out("G(q) [N m]", (n,), dyn.gravity_torque())),
    ]


def model_only_specs(chain: Chain, graph: Graph, dyn: Dynamics) -> list[FunctionSpec]:
    """The model's specs after shared_specs' (on a graph that holds theirs): friction,
    inverse and forward dynamics, kinematics, a planar 2R arm's inverse kinematics."""
    n = chain.dof
    arg_q, arg_dq, arg_ddq, arg_tau = _arguments(n)
    q, dq, ddq, tau = (a.symbols for a in (arg_q, arg_dq, arg_ddq, arg_tau))
    specs = [
        FunctionSpec("friction_torque", "Friction F(dq) = Fv dq + Fc sign(dq), sign(0) = 0.", (arg_dq,),
                     _out("F(dq) [N m]", (n,), dyn.friction_torque(dq))),
        FunctionSpec("inverse_dynamics", "Inverse dynamics tau = M ddq + C dq + G + F.",
                     (arg_q, arg_dq, arg_ddq), _out("tau [N m]", (n,), dyn.inverse_dynamics(dq, ddq))),
        FunctionSpec("forward_dynamics", "Forward dynamics ddq = M^-1 (tau - C dq - G - F).",
                     (arg_q, arg_dq, arg_tau), _out("ddq [rad/s^2]", (n,), dyn.forward_dynamics(dq, tau))),
        FunctionSpec("end_effector_pose", "End-effector pose: homogeneous transform of frame n in "
                     "the world frame (base pose composed with the DH chain).", (arg_q,),
                     _out("T [m], 4x4 row-major", (4, 4), _flat(end_effector_pose(graph, chain, q)))),
        FunctionSpec("jacobian", "Geometric Jacobian of the end-effector origin in world axes, "
                     "linear rows first.", (arg_q,),
                     _out("J, 6 x n row-major", (6, n), _flat(jacobian(graph, chain, q)))),
    ]
    if is_planar_2r(chain):
        specs.append(_inverse_kinematics_spec(chain))
    return specs


def _out(doc, shape, exprs) -> tuple[Argument]:
    return (Argument("out", shape, doc, expressions=tuple(exprs)),)


def identification_specs(dyn: Dynamics) -> tuple[list[FunctionSpec], BaseParameters]:
    """The regressor's and the base parameters' specs (the model's last two), derived on
    dyn's graph, and the base parameters."""
    arg_q, arg_dq, arg_ddq, _ = _arguments(dyn.n)
    q, dq, ddq = arg_q.symbols, arg_dq.symbols, arg_ddq.symbols
    columns = grouped_columns(dyn, dq, ddq)
    kept, base = base_parameters(dyn, columns, q, dq, ddq)
    n, p = dyn.n, base.count
    regressor = FunctionSpec(
        "regressor", f"Base-parameter regressor Y(q, dq, ddq), inverse_dynamics = Y @ base_parameters(): "
        f"{base.inertial} inertial base parameters, then one viscous (dq_i) and one Coulomb (sign dq_i) "
        "column per joint (docs/identification.md).", (arg_q, arg_dq, arg_ddq),
        (Argument("out", (n, p), "Y, n x p row-major", expressions=_flat(regressor_rows(dyn, columns, kept, dq))),))
    values = FunctionSpec(
        "base_parameters", "Base parameters beta of this robot file (regressor's columns). Each inertial one is "
        "a combination of the standard parameters of link i: mass M, first moments MX, MY, MZ (m c) and "
        "inertia XX..ZZ about the origin of link frame i, in its axes; the payload is part of the last link. "
        "Names: the grouped parameter kept (in joint frame i). " + " ".join(describe(base)), (),
        (Argument("out", (p,), "beta [SI units of each parameter]", expressions=base.values),))
    return [regressor, values], base


def _inverse_kinematics_spec(chain: Chain) -> FunctionSpec:
    x, y = sp.symbols("target0 target1", real=True)
    up, down, reach = planar_2r_inverse_kinematics(chain, x, y)
    return FunctionSpec(
        "inverse_kinematics",
        "Analytic inverse kinematics of the planar 2R arm for a tip at (x, y) in the base plane. "
        "out = [q1_up, q2_up, q1_down, q2_down, reach]; elbow up is q2 >= 0. reach = 1 - cos(q2)^2 "
        "is negative when the target is unreachable; the angles are then those of the nearest "
        "stretched or folded pose (cos q2 clipped to [-1, 1]).",
        (Argument("target", (2,), "tip position (x, y) in the base frame [m]", (x, y)),),
        (Argument("out", (5,), "both elbow solutions [rad] and the reach measure",
                  expressions=(*up, *down, reach)),))
