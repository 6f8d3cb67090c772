"""The flight controller of a robot with a platform: the geometric tracking controller on SE(3)
of Lee, Leok and McClamroch (CDC 2010) for position and yaw, then rotor allocation with
desaturation (docs/aerial.md, "The flight controller").  Not an arm law: it is not in the
registry and never in LAWS; derive writes it as its own module, ``<robot>_flight_control``,
with the functions ``flight_init``, ``flight_reset`` and ``flight_step`` (C: prefixed
``<robot>_``).

World z up, body z up through the rotors (derive/input/platform.py).  The paper's frames are
z down, with the thrust along -b3 and gravity along +e3; here the thrust is along +b3 and
gravity is the world vector g (0, 0, -|g|), so its two minus signs go:

    F_des = -k_x e_x - k_v e_v - m g + m a_d          (paper: -k_x e_x - k_v e_v - m g e3 + m a_d)
    f     = F_des . R e3,   b3_d = F_des / |F_des|    (paper: -F_des . R e3, -F_des/|F_des|)

The attitude part is frame-free and unchanged:

    e_R = 1/2 vee(R_d^T R - R^T R_d),   e_Omega = Omega   (Omega_d = 0)
    M   = -k_R e_R - k_Omega e_Omega + Omega x J Omega

Omega_d = 0: the paper's Omega_d and its derivative need the derivatives of F_des, i.e. the
measured acceleration and jerk; for set-points and slow references they vanish, and the
attitude loop is several times faster than the position loop (flight_design.py), so what
they would feed forward is a small lag.  Gains are per axis (diagonal), as Lee et al. allow.

Integral terms, an option (not in Lee et al. 2010, off by default: k_i = k_I = 0): the arm's
centre of mass off the thrust axis is a steady torque, which the law above balances only with a
steady e_R, hence a tilted b3_d and a steady position error (0.21 m on the paper's drone arm
held straight out).  F_des gains -F_i and M gains -M_I, F_i = k_i sum(e_x dt) and M_I =
k_I sum(e_R dt), each error clipped to a band and each term bounded (anti-windup).

Safeguards (each a choice, docs/aerial.md): |F_des| below ``min_force`` -> b3_d = e3 (a
commanded free fall keeps the platform level); b3_d within ``heading_sine_min`` of the yaw
direction b1c -> the heading reference turns by 90 degrees about the vertical, e3 x b1c, which
is perpendicular to b3_d there (no continuous choice exists: the hairy ball theorem).
"""
from __future__ import annotations

import math

import sympy as sp

from ..codegen.module import Module
from ..codegen.program import Argument, FunctionSpec, lower
from ..mechanics.graph import Graph, cross, dot, number
from .flight_design import (
    FLIGHT_SAMPLE_TIME,
    INTEGRAND_BAND,
    FlightDesign,
    allocation_inverse,
    design,
)
from .law import (
    COUNT_MAX,
    NON_NEGATIVE,
    POSITIVE,
    Field,
    IsFinite,
    LawError,
    between,
    check_defaults,
    clip,
    count,
    domains,
    field_symbols,
)
from .parts import largest, smallest
from .specs import struct_argument

TITLE = "Flight controller (Lee, Leok, McClamroch 2010)"
#: A quaternion of squared norm below this is a fault (it names no rotation) [-].
QUATERNION_NORM2_MIN = 1e-6
#: Guards divisions whose operand the branch above already keeps away from zero [-].
TINY = 1e-9
E3 = (0, 0, 1)


class FlightSymbols:
    """The measurement and reference symbols of a step."""

    def __init__(self):
        vec = lambda name, n=3: [sp.Symbol(f"{name}{i}", real=True) for i in range(n)]  # noqa: E731
        self.p, self.quat, self.v, self.omega = vec("pos"), vec("quat", 4), vec("vel"), vec("omega")
        self.p_ref, self.v_ref, self.a_ref = vec("pos_ref"), vec("vel_ref"), vec("acc_ref")
        self.yaw_ref = sp.Symbol("yaw_ref", real=True)

    def inputs(self) -> list:
        return self.p + self.quat + self.v + self.omega + self.p_ref + self.v_ref + self.a_ref + [self.yaw_ref]


def parameters(robot, d: FlightDesign) -> list[Field]:
    gains = d.gains()
    J = d.inertia
    fields = [Field("mass", (), "the whole system's mass, platform + arm + payload [kg]", (d.mass,),
                    domain=POSITIVE),
              Field("inertia", (3, 3), "inertia J of the feed-forward Omega x J Omega, body axes [kg m^2]",
                    (J[0], 0.0, 0.0, 0.0, J[1], 0.0, 0.0, 0.0, J[2])),
              Field("gravity", (3,), "gravity, world axes (z up) [m/s^2]", tuple(map(float, robot.platform.gravity))),
              Field("k_x", (3,), "position gain per world axis [N/m]", tuple(gains["k_x"]), domain=POSITIVE),
              Field("k_v", (3,), "velocity gain per world axis [N s/m]", tuple(gains["k_v"]), domain=POSITIVE),
              Field("k_R", (3,), "attitude gain per body axis [N m]", tuple(gains["k_R"]), domain=POSITIVE),
              Field("k_omega", (3,), "angular velocity gain per body axis [N m s/rad]", tuple(gains["k_omega"]),
                    domain=POSITIVE),
              Field("min_force", (), "|F_des| below which b3_d = e3 [N]",
                    (float(f"{0.01 * d.mass * _norm(robot.platform.gravity):.10g}"),), domain=POSITIVE),
              Field("heading_sine_min", (), "|b3_d x b1c| below which the heading turns to e3 x b1c [-]",
                    (0.01,), domain=between(0, 1)),
              # integral action (not in Lee et al. 2010): off by default, FLIGHT_DESIGN["integral"]
              # holds the rule's gains to switch it on
              Field("dt", (), "sample time, for the integral terms [s]", (FLIGHT_SAMPLE_TIME,), domain=POSITIVE),
              Field("k_i", (3,), "position integral gain per world axis, 0: off [N/(m s)]", (0.0,) * 3,
                    domain=NON_NEGATIVE),
              Field("k_I", (3,), "attitude integral gain per body axis, 0: off [N m/s]", (0.0,) * 3,
                    domain=NON_NEGATIVE),
              Field("position_band", (), "the position integral integrates e_x clipped to +-this [m]",
                    (INTEGRAND_BAND,), domain=NON_NEGATIVE),
              Field("attitude_band", (), "the attitude integral integrates e_R clipped to +-this [-]",
                    (INTEGRAND_BAND,), domain=NON_NEGATIVE),
              Field("force_integral_max", (3,), "bound of the position integral term per axis [N]",
                    tuple(d.integral["force_integral_max"]), domain=NON_NEGATIVE),
              Field("moment_integral_max", (3,), "bound of the attitude integral term per axis [N m]",
                    tuple(d.integral["moment_integral_max"]), domain=NON_NEGATIVE)]
    if robot.platform.has_rotors:
        fields.append(Field("max_thrust", (len(robot.platform.rotors),), "thrust limit per rotor [N]",
                            tuple(float(r.max_thrust) for r in robot.platform.rotors), domain=POSITIVE))
    return fields


def state_fields(robot) -> list[Field]:
    """The state's fields.  Their reset values are set in flight_specs: hover thrusts, which
    depend on the parameters (mass, gravity, max_thrust)."""
    if robot.platform.has_rotors:
        n = len(robot.platform.rotors)
        fields = [Field("thrust_prev", (n,), "thrusts applied at the previous step [N]"),
                  Field("allocation_scale", (2,), "diagnostic: the shares of the roll/pitch and of the "
                        "yaw moment the rotors could give this step [-]")]
    else:
        fields = [Field("wrench_prev", (6,), "body wrench applied at the previous step [N, N m]")]
    return fields + [
        Field("force_integral", (3,), "position integral term k_i sum(e_x dt), clamped, world axes [N]"),
        Field("moment_integral", (3,), "attitude integral term k_I sum(e_R dt), clamped, body axes [N m]"),
        Field("command", (4,), "diagnostic: collective thrust f [N] and moment M [N m] before allocation"),
        Field("faults", (), "steps with a non-finite input or a zero quaternion (held the previous "
              f"output), stops at {COUNT_MAX} [-]", kind="int")]


def _norm(v) -> float:
    return math.sqrt(sum(float(x) ** 2 for x in v))


class Symbols:
    """Parameter or state symbols by field name."""

    def __init__(self, prefix: str, fields):
        self.by_name = {f.name: field_symbols(prefix, f) for f in fields}

    def __getitem__(self, name):
        return self.by_name[name]


def rotation(g: Graph, quat) -> list:
    """R (body -> world) of a quaternion (x, y, z, w) of any non-zero norm: s = 2/|quat|^2
    makes it a rotation without a square root."""
    x, y, z, w = quat
    s = g.let(2 / largest(x * x + y * y + z * z + w * w, QUATERNION_NORM2_MIN))
    return g.mat([[1 - s * (y * y + z * z), s * (x * y - z * w), s * (x * z + y * w)],
                  [s * (x * y + z * w), 1 - s * (x * x + z * z), s * (y * z - x * w)],
                  [s * (x * z - y * w), s * (y * z + x * w), 1 - s * (x * x + y * y)]])


def desired_force(g: Graph, P, sym: FlightSymbols, R, integral) -> tuple[list, list]:
    """F_des = -k_x e_x - k_v e_v - F_i - m g + m a_d, world axes (e_v from the body velocity,
    F_i the position integral term); returns (F_des, e_x)."""
    m, k_x, k_v, gravity = P["mass"][0], P["k_x"], P["k_v"], P["gravity"]
    v_world = [dot(R[i], sym.v) for i in range(3)]
    e_x = g.vec([sym.p[i] - sym.p_ref[i] for i in range(3)])
    e_v = [v_world[i] - sym.v_ref[i] for i in range(3)]
    return g.vec([-k_x[i] * e_x[i] - k_v[i] * e_v[i] - integral[i] - m * gravity[i] + m * sym.a_ref[i]
                  for i in range(3)]), e_x


def desired_attitude(g: Graph, P, F, yaw) -> list:
    """R_d = [b1_d, b2_d, b3_d] as columns (three column lists)."""
    size = g.let(sp.sqrt(dot(F, F)))
    lifting = size > P["min_force"][0]
    b3 = g.vec([sp.Piecewise((F[i] / largest(size, P["min_force"][0], TINY), lifting), (E3[i], True))
                for i in range(3)])
    b1c = [sp.cos(yaw), sp.sin(yaw), sp.Integer(0)]
    turned = cross(E3, b1c)
    c, c_turned = g.vec(cross(b3, b1c)), g.vec(cross(b3, turned))
    cc = g.let(dot(c, c))
    regular = cc > P["heading_sine_min"][0] ** 2
    chosen = g.vec([sp.Piecewise((c[i], regular), (c_turned[i], True)) for i in range(3)])
    length = g.let(sp.sqrt(largest(dot(chosen, chosen), TINY)))
    b2 = g.vec([x / length for x in chosen])
    b1 = g.vec(cross(b2, b3))
    return [b1, b2, b3]


def attitude_error(g: Graph, R, Rd_columns) -> list:
    """e_R = 1/2 vee(R_d^T R - R^T R_d); A = R_d^T R has A_ij = b_i . r_j."""
    r = [[R[k][j] for k in range(3)] for j in range(3)]      # columns of R
    A = [[dot(Rd_columns[i], r[j]) for j in range(3)] for i in range(3)]
    return g.vec([(A[2][1] - A[1][2]) / 2, (A[0][2] - A[2][0]) / 2, (A[1][0] - A[0][1]) / 2])


def moment(g: Graph, P, sym: FlightSymbols, e_R, integral) -> list:
    """M = -k_R e_R - k_Omega Omega - M_I + Omega x J Omega (M_I the attitude integral term)."""
    J, w = P["inertia"], sym.omega
    Jw = [dot(J[3 * i:3 * i + 3], w) for i in range(3)]
    gyro = cross(w, Jw)
    return g.vec([-P["k_R"][i] * e_R[i] - P["k_omega"][i] * w[i] - integral[i] + gyro[i] for i in range(3)])


def integrated(P, term, gain, error, band, bound) -> list:
    """The integral term after this sample, by forward Euler of the error clipped to +-band, the
    term clamped to +-bound: a large transient error (a 90 degree attitude, a 0.5 m offset)
    winds it up no faster than a small steady one, which is what it is for."""
    return [clip(term[i] + P["dt"][0] * gain[i] * clip(error[i], -band, band), -bound[i], bound[i])
            for i in range(3)]


def allocate(g: Graph, rotors, max_thrust, f, M) -> tuple[list, list]:
    """Thrusts for (f, M) with the priorities roll/pitch, then collective thrust, then yaw:
    the roll/pitch part is scaled (s <= 1) until its spread fits the rotors' range, the
    collective shifted (by as little as possible) until every rotor is in [0, max], and the
    yaw part scaled (lam <= 1) into the room left.  Returns (thrusts, [s, lam])."""
    P = allocation_inverse(rotors)
    n = len(rotors)
    num = lambda x: number(float(x))   # noqa: E731  (each exact value rounded once)
    unit, inv_unit = [num(P[i, 0]) for i in range(n)], [num(1 / P[i, 0]) for i in range(n)]
    tilt = g.vec([num(P[i, 1]) * M[0] + num(P[i, 2]) * M[1] for i in range(n)])
    yaw = g.vec([num(P[i, 3]) * M[2] for i in range(n)])
    # in units of collective thrust: tilt rho_i = tilt_i / unit_i, capacity max_i / unit_i
    rho = g.vec([tilt[i] * inv_unit[i] for i in range(n)])
    lowest = g.let(smallest(*rho))
    s = g.let(smallest(1, *[max_thrust[i] * inv_unit[i] / largest(rho[i] - lowest, TINY) for i in range(n)]))
    spread = g.vec([f * unit[i] + s * tilt[i] for i in range(n)])
    shift_low = g.let(largest(*[-spread[i] * inv_unit[i] for i in range(n)]))
    shift_high = g.let(smallest(*[(max_thrust[i] - spread[i]) * inv_unit[i] for i in range(n)]))
    shift = g.let(smallest(largest(0, shift_low), shift_high))
    tilted = g.vec([spread[i] + shift * unit[i] for i in range(n)])
    room = [sp.Piecewise((max_thrust[i] - tilted[i], yaw[i] > 0), (tilted[i], True)) for i in range(n)]
    # a rotor with no yaw share does not limit the yaw (the denominator guard keeps the Python,
    # which computes both branches' terms, from dividing by zero)
    share = [sp.Piecewise((room[i] / largest(sp.Abs(yaw[i]), TINY), sp.Abs(yaw[i]) > TINY), (1, True))
             for i in range(n)]
    lam = g.let(largest(0, smallest(1, *share)))
    thrusts = [clip(tilted[i] + lam * yaw[i], 0, max_thrust[i]) for i in range(n)]
    return thrusts, [s, lam]


def flight_specs(robot, d: FlightDesign) -> tuple[list[FunctionSpec], Graph, list[Field]]:
    """The flight controller's specs, their graph and its parameter fields."""
    g = Graph("fl")
    params, state = parameters(robot, d), state_fields(robot)
    check_defaults(params, lambda message: _fail(f"flight controller of {robot.name}: {message}"))
    P, S, sym = Symbols("p", params), Symbols("s", state), FlightSymbols()
    rotors = robot.platform.rotors
    R = rotation(g, sym.quat)
    F, e_x = desired_force(g, P, sym, R, S["force_integral"])
    f = g.let(sum(F[i] * R[i][2] for i in range(3)))
    e_R = attitude_error(g, R, desired_attitude(g, P, F, sym.yaw_ref))
    M = moment(g, P, sym, e_R, S["moment_integral"])
    norm2 = sum(x * x for x in sym.quat)
    valid = sp.And(*[IsFinite(x) for x in sym.inputs()], norm2 >= QUATERNION_NORM2_MIN)
    hold = lambda new, old: [sp.Piecewise((a, valid), (b, True)) for a, b in zip(new, old)]  # noqa: E731
    weight = P["mass"][0] * sp.sqrt(dot(P["gravity"], P["gravity"]))
    if rotors:
        thrusts, scales = allocate(g, rotors, P["max_thrust"], f, M)
        output_name, output_doc, previous = "thrusts", "rotor thrusts [N], in [0, max_thrust]", "thrust_prev"
        hover, _ = allocate(g, rotors, P["max_thrust"], weight, [0, 0, 0])
        reset = {"thrust_prev": hover, "allocation_scale": [1, 1]}
        next_state = {"allocation_scale": hold(scales, S["allocation_scale"])}
    else:
        thrusts = [0, 0, f] + M
        output_name, output_doc, previous = "wrench", "body wrench: force (body axes) [N], torque [N m]", "wrench_prev"
        reset = {"wrench_prev": [0, 0, weight, 0, 0, 0]}
        next_state = {}
    applied = hold(thrusts, S[previous])
    next_state.update({
        previous: applied,
        "force_integral": hold(integrated(P, S["force_integral"], P["k_i"], e_x, P["position_band"][0],
                                          P["force_integral_max"]), S["force_integral"]),
        "moment_integral": hold(integrated(P, S["moment_integral"], P["k_I"], e_R, P["attitude_band"][0],
                                           P["moment_integral_max"]), S["moment_integral"]),
        "command": hold([f] + M, S["command"]),
        "faults": [count(S["faults"][0], sp.Not(valid))]})
    reset.update({"force_integral": [0] * 3, "moment_integral": [0] * 3, "command": [weight, 0, 0, 0],
                  "faults": [0]})
    return _specs(robot, params, state, reset, next_state, sym, output_name, output_doc, applied), g, params


def _fail(message: str):
    raise LawError(message)


def _specs(robot, params, state, reset, next_state, sym, output_name, output_doc, applied):
    name = robot.name
    params_type, state_type = f"{name}_flight_params", f"{name}_flight_state"
    params_in = struct_argument("p", "params", params_type, f"{TITLE}: parameters (gains)", params)
    defaults = {f.name: [sp.Float(x) if not float(x).is_integer() else sp.Integer(int(x)) for x in f.default]
                for f in params}
    params_out = struct_argument("p", "params", params_type, params_in.doc, params, defaults)
    doc = f"{TITLE}: controller state"
    state_in = struct_argument("s", "state", state_type, doc, state)
    state_reset = struct_argument("s", "state", state_type, doc, state, reset)
    state_next = struct_argument("s", "state", state_type, doc, state, next_state)
    vector = lambda arg, symbols, text: Argument(arg, (len(symbols),), text, tuple(symbols))  # noqa: E731
    inputs = (params_in, state_in,
              vector("p", sym.p, "position of the body origin, world axes (z up) [m]"),
              vector("quat", sym.quat, "attitude quaternion (x, y, z, w), body -> world [-]"),
              vector("v", sym.v, "linear velocity of the body origin, body axes [m/s]"),
              vector("omega", sym.omega, "angular velocity, body axes [rad/s]"),
              vector("p_ref", sym.p_ref, "reference position, world axes [m]"),
              vector("v_ref", sym.v_ref, "reference velocity, world axes [m/s]"),
              vector("a_ref", sym.a_ref, "reference acceleration, world axes [m/s^2]"),
              Argument("yaw_ref", (), "reference yaw, about world z from world x [rad]", (sym.yaw_ref,)))
    output = Argument(output_name, (len(applied),), output_doc, expressions=tuple(applied))
    return [
        FunctionSpec("flight_init", f"{TITLE}: default parameters, computed from the robot's mass, "
                     "inertia and rotors (docs/aerial.md).", (), (params_out,)),
        FunctionSpec("flight_reset", f"{TITLE}: the state before the first step (the previous output "
                     "is hover: the weight shared by the rotors).", (params_in,), (state_reset,)),
        FunctionSpec("flight_step", f"{TITLE}: one control step, from the platform's measured state and "
                     "the position and yaw references; the integral terms (off by default) are updated "
                     "after the output. A NaN or infinite input, or a zero quaternion, "
                     "holds the previous output and the state, and counts a fault.", inputs,
                     (state_next, output)),
    ]


def flight_module(robot, progress=lambda message: None) -> Module:
    """The flight controller's module (<robot>_flight_control) of a robot with a platform."""
    d = design(robot)
    specs, graph, params = flight_specs(robot, d)
    programs = []
    for spec in specs:
        progress(f"simplifying {spec.name}")
        programs.append(lower(spec, graph))
    constants = (("FLIGHT_DESIGN", d.summary()), ("FLIGHT_DOMAINS", domains(params)))
    return Module(robot.name, "flight_control", f"flight controller of {robot.name}", tuple(programs),
                  robot.dof, (), constants)

