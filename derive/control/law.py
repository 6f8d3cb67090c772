"""Control laws as data: parameters with defaults, a state with its reset values, the torque
and the next state, all as sympy expressions.

A law (one module per law in this package, listed in :mod:`derive.control.registry`) only
states its own maths.  :func:`wrap_law` adds what every
controller shares, so that no law can forget it:

* parameters ``dt`` (sample time, s) and ``tau_max`` (per joint, N m, from the robot file);
* actuator saturation: the law's raw torque is clipped to +-tau_max, and the law's state
  update sees the *saturated* torque (``ControlSymbols.tau_sat``), so observers and adaptive
  laws are fed what was really applied (anti-windup);
* the non-finite fallback: if any measurement or reference is NaN or infinite, the step
  outputs the previous applied torque, leaves every state unchanged and counts a fault.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field, replace

import sympy as sp
from sympy.logic.boolalg import BooleanFunction

from ...domains import NON_NEGATIVE, POSITIVE, SWITCH, Domain, between  # noqa: F401 (the laws' import)
from ..canonical import canonical_condition


class IsFinite(BooleanFunction):
    """isfinite(x) as a sympy boolean (printed as C99 isfinite / math.isfinite)."""
    nargs = 1


@dataclass(frozen=True)
class Field:
    name: str
    shape: tuple[int, ...]
    doc: str
    default: tuple = ()       # parameters: numbers, flattened row-major
    reset: tuple = ()         # state: reset expressions (of parameters, q, dq), flattened
    kind: str = "real"        # "real", or "int" for counters and flags (int32_t in C)
    held: bool = False        # state: computed at reset, then carried unchanged by every step
    domain: Domain | None = None   # parameters: where the maths holds (None: any real number)

    @property
    def size(self) -> int:
        size = 1
        for s in self.shape:
            size *= s
        return size


#: Largest value of a counter: counters stop there (int32_t in C, where overflow is undefined).
COUNT_MAX = 2 ** 31 - 1


def field_symbols(prefix: str, f: Field) -> list[sp.Symbol]:
    if f.kind == "int":
        return [sp.Symbol(f"{prefix}_{f.name}_{k}", integer=True) for k in range(f.size)]
    return [sp.Symbol(f"{prefix}_{f.name}_{k}", real=True) for k in range(f.size)]


def count(counter, condition):
    """counter + 1 where condition holds, saturating at COUNT_MAX (integer-valued)."""
    return sp.Piecewise((counter + 1, sp.And(condition, counter < COUNT_MAX)), (counter, True))


class ControlSymbols:
    """The symbols a law is written in: measurements, references, time, applied torque."""

    def __init__(self, n: int):
        self.n = n
        vec = lambda name: [sp.Symbol(f"{name}{i}", real=True) for i in range(n)]  # noqa: E731
        self.t = sp.Symbol("t", real=True)
        self.q, self.dq = vec("q"), vec("dq")
        self.qr, self.dqr, self.ddqr = vec("qr"), vec("dqr"), vec("ddqr")
        self.tau_sat = vec("tau_sat")


@dataclass
class ControlLaw:
    """One controller.  ``params`` and ``state`` are declared first; ``param(name)`` and
    ``state_of(name)`` give their symbols (flattened row-major) to write the maths with.
    Diagnostics (the sliding variable, the gain in force, a switch time...) are state fields
    too: written each step, readable by the caller, never read back by the law."""
    name: str                  # a C identifier, e.g. "bfasmc_nn"
    title: str                 # e.g. "BFASMC-NN (Chen et al. 2026)"
    doc: str
    n: int
    params: list[Field] = field(default_factory=list)
    state: list[Field] = field(default_factory=list)
    tau: list = field(default_factory=list)                 # raw torque, n expressions
    next_state: dict = field(default_factory=dict)          # field name -> expressions

    def param(self, name: str) -> list[sp.Symbol]:
        return field_symbols("p", self._field(self.params, name))

    def state_of(self, name: str) -> list[sp.Symbol]:
        return field_symbols("s", self._field(self.state, name))

    @staticmethod
    def _field(fields, name):
        for f in fields:
            if f.name == name:
                return f
        raise KeyError(name)


class LawError(ValueError):
    """A control law that cannot be generated; the message names the law and the field."""


def check(law: ControlLaw) -> None:
    """A law's declarations and maths agree: unique field names, defaults and resets of the
    declared sizes, one torque per joint, and a next-state value for exactly the state fields."""
    def fail(message):
        raise LawError(f"law {law.name!r}: {message}")
    if not law.name.isidentifier():
        fail("the name is not an identifier")
    for kind, fields in (("parameter", law.params), ("state field", law.state)):
        names = [f.name for f in fields]
        for duplicate in sorted(n for n, count in Counter(names).items() if count > 1):
            fail(f"two {kind}s are named {duplicate!r}")
    for f in law.params + law.state:
        if f.kind not in ("real", "int"):
            fail(f"field {f.name!r} has kind {f.kind!r} (real or int)")
    for f in law.params:
        if f.kind != "real":
            fail(f"parameter {f.name!r} is not real (only state fields may be integers)")
        if len(f.default) != f.size:
            fail(f"parameter {f.name!r} has size {f.size} but {len(f.default)} default values")
    check_defaults(law.params, fail)
    for f in law.state:
        if len(f.reset) != f.size:
            fail(f"state field {f.name!r} has size {f.size} but {len(f.reset)} reset values")
    if len(law.tau) != law.n:
        fail(f"the torque has {len(law.tau)} entries for {law.n} joints")
    declared, updated = [f.name for f in law.state], list(law.next_state)
    for name in updated:
        if name not in declared:
            fail(f"the state update sets {name!r}, which is not a state field")
    for f in law.state:
        if f.held:                  # its next value is itself (wrap_law writes it)
            if f.name in law.next_state and list(law.next_state[f.name]) != law.state_of(f.name):
                fail(f"the state update changes the held field {f.name!r}")
            continue
        if f.name not in law.next_state:
            fail(f"the state update does not set state field {f.name!r}")
        if len(law.next_state[f.name]) != f.size:
            fail(f"the state update of {f.name!r} has {len(law.next_state[f.name])} values "
                 f"for a field of size {f.size}")


def with_defaults(law: ControlLaw, values: dict) -> ControlLaw:
    """The law with new parameter defaults (field name -> a float, or values flattened
    row-major); the maths is unchanged."""
    params = []
    for f in law.params:
        if f.name in values:
            value = values[f.name]
            flat = tuple(float(x) for x in (value if isinstance(value, (list, tuple)) else [value]))
            if len(flat) != f.size:
                raise LawError(f"law {law.name!r}: default of {f.name!r} has {len(flat)} values "
                               f"for a field of size {f.size}")
            if (bad := outside(f, flat)) is not None:
                raise LawError(f"law {law.name!r}: default {bad:g} of {f.name!r} is outside its "
                               f"domain ({f.domain.describe()})")
            f = replace(f, default=flat)
        params.append(f)
    return replace(law, params=params)


def outside(f: Field, values) -> float | None:
    """The first of values outside the field's domain, or None."""
    return None if f.domain is None else f.domain.first_outside(values)


def check_defaults(params, fail) -> None:
    """Every parameter's defaults inside its domain (fail(message) otherwise)."""
    for f in params:
        if (bad := outside(f, f.default)) is not None:
            fail(f"the default {bad:g} of parameter {f.name!r} is outside its domain ({f.domain.describe()})")


def domains(params) -> dict:
    """The parameters' domains as the generated module holds them (DOMAINS[law],
    FLIGHT_DOMAINS): field -> Domain.as_dict(), the fields that have one."""
    return {f.name: f.domain.as_dict() for f in params if f.domain is not None}


def clip(x, low, high):
    # evaluate=False: sympy's Min/Max otherwise query assumptions on the whole expression,
    # which takes seconds per call on a controller's terms.
    return sp.Min(sp.Max(x, low, evaluate=False), high, evaluate=False)


def saturate(tau, limit):
    """clip(tau, -limit, limit) as branches: compares and selects in C, where fminf and fmaxf
    are library calls of about 40 instructions each on a Cortex-M4.  A NaN tau gives -limit,
    as fmin(fmax(tau, -limit), limit) does.  One relational per branch, on tau itself: sympy
    rewrites a Piecewise inside a conjunction into ITE, which CasADi cannot translate.

    The conditions are in the canonical form sympy's Piecewise gives them, built without
    evaluation (canonical.canonical_condition): evaluating a relational on a whole torque
    expression asks the assumption system about all of it (a third of the laws' derivation),
    and for a law whose torque depends on its inputs it cannot decide it anyway.  (Were the
    torque a constant that sympy could compare with the limit, the branch would stay, and be
    correct.)
    The three branches hold three different values, so Piecewise's evaluation would merge
    or drop none of them."""
    return sp.Piecewise((limit, canonical_condition(sp.Ge(tau, limit, evaluate=False))),
                        (tau, canonical_condition(sp.Gt(tau, -limit, evaluate=False))),
                        (-limit, True), evaluate=False)


def wrap_law(law: ControlLaw, sym: ControlSymbols, torque_limits, default_dt: float) -> ControlLaw:
    """The law with the shared parameters, saturation and the non-finite fallback."""
    check(law)
    n = law.n
    common_params = [Field("dt", (), "sample time [s]", (default_dt,), domain=POSITIVE),
                     Field("tau_max", (n,), "actuator torque limits [N m]", tuple(torque_limits), domain=POSITIVE)]
    common_state = [Field("tau_prev", (n,), "torque applied at the previous step [N m]", reset=(0,) * n),
                    Field("faults", (), "steps with a non-finite input (held the previous torque), "
                          f"stops at {COUNT_MAX} [-]", reset=(0,), kind="int")]
    wrapped = ControlLaw(law.name, law.title, law.doc, n, law.params + common_params,
                         law.state + common_state)
    tau_max = wrapped.param("tau_max")
    saturated = [saturate(tau, limit) for tau, limit in zip(law.tau, tau_max)]
    inputs = sym.q + sym.dq + sym.qr + sym.dqr + sym.ddqr + [sym.t]
    finite = sp.And(*[IsFinite(x) for x in inputs])
    previous = wrapped.state_of("tau_prev")
    applied = [sp.Piecewise((s, finite), (p, True), evaluate=False) for s, p in zip(saturated, previous)]
    substitute = dict(zip(sym.tau_sat, saturated))
    for f in law.state:
        old = law.state_of(f.name)
        if f.held:
            wrapped.next_state[f.name] = old
            continue
        new = [sp.sympify(e).xreplace(substitute) for e in law.next_state[f.name]]
        wrapped.next_state[f.name] = [sp.Piecewise((e, finite), (o, True), evaluate=False) for e, o in zip(new, old)]
    wrapped.next_state["tau_prev"] = applied
    faults = wrapped.state_of("faults")[0]
    wrapped.next_state["faults"] = [count(faults, sp.Not(finite))]
    wrapped.tau = applied
    check(wrapped)
    return wrapped
