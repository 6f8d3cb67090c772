"""Pieces the laws share: the sample-time symbol, sig^a, 0/1 flags, gain declarations, the
tracking errors and the discrete linear extended state observer (docs/controllers.md,
sections "Conventions" and "LESO")."""
from __future__ import annotations

import sympy as sp

from .law import ControlLaw, ControlSymbols, Domain, Field

#: The wrapper's sample-time symbol (``wrapped.param("dt")[0]``).
DT = sp.Symbol("p_dt_0", real=True)


def sig(x, a):
    """sig^a(x) = |x|^a sign(x); finite for a >= 0 (0^0 = 1 is multiplied by sign(0) = 0)."""
    return sp.Abs(x) ** a * sp.sign(x)


def smallest(*args):
    # evaluate=False: sympy would otherwise compare large arguments symbolically (slow)
    return sp.Min(*args, evaluate=False)


def largest(*args):
    return sp.Max(*args, evaluate=False)


def capped(x, cap):
    """min(x, cap) as a branch: a compare and a select in C, where fmin is a library call on
    a Cortex-M4 (about 20 instructions).  A NaN x gives cap, as fmin(x, cap) does."""
    return sp.Piecewise((x, x < cap), (cap, True))


def on(flag):
    """A 0/1 parameter or state flag as a condition."""
    return flag > sp.Rational(1, 2)


def held(name: str, shape: tuple, doc: str, values) -> Field:
    """A state field computed from the parameters at reset and carried unchanged by every step
    (its next value is itself): the parameter-only terms of a step, such as exponentials of
    bandwidths, evaluated once per reset instead of once per sample.  A change of the
    parameters they depend on takes effect at the next reset."""
    return Field(name, shape, f"{doc}; from the parameters at reset, then held", reset=tuple(values), held=True)


def vector(name: str, n: int, value, doc: str, domain: Domain | None = None) -> Field:
    return Field(name, (n,), doc, (float(value),) * n, domain=domain)


def scalar(name: str, value, doc: str, domain: Domain | None = None) -> Field:
    return Field(name, (), doc, (float(value),), domain=domain)


def errors(sym: ControlSymbols):
    """e = q - q_d and e' = dq - dq_d (the paper writes q_r - q; docs/controllers.md)."""
    e = [q - r for q, r in zip(sym.q, sym.qr)]
    de = [dq - dr for dq, dr in zip(sym.dq, sym.dqr)]
    return e, de


# ---- linear extended state observer ---------------------------------------------------------

def eso_fields(law: ControlLaw, sym: ControlSymbols, g) -> list[Field]:
    """The LESO's state: the predicted estimate, the diagnostic f_hat, and the observer gains,
    computed from wo and dt at reset and held (``held``).  Needs the law's ``wo`` parameter."""
    n, reset = sym.n, []
    for i in range(n):
        reset += [sym.q[i], sym.dq[i], 0]
    wo, gains = law.param("wo"), []
    for i in range(n):
        bz = g.let(sp.exp(-wo[i] * DT))
        gains += [1 - bz ** 3, 3 * (1 - bz) ** 2 * (1 + bz) / (2 * DT), (1 - bz) ** 3 / DT ** 2]
    return [Field("z", (n, 3), "LESO estimate per joint, predicted for the next sample: "
                  "z1 [rad], z2 [rad/s], z3 total disturbance [rad/s^2]", reset=tuple(reset)),
            Field("f_hat", (n,), "diagnostic: corrected total-disturbance estimate z3 of "
                  "this sample [rad/s^2]", reset=(0,) * n),
            held("eso_gains", (n, 3), "LESO correction gains per joint, the triple pole at "
                 "exp(-wo dt): l1 [-], l2 [1/s], l3 [1/s^2]", gains)]


def eso_correct(law: ControlLaw, sym: ControlSymbols, g):
    """The ESO estimates of this sample: the stored prediction corrected with y = q by the
    held gains of the current form (triple observer pole at exp(-wo dt))."""
    z, gains = law.state_of("z"), law.state_of("eso_gains")
    corrected = []
    for i in range(sym.n):
        zp, li = z[3 * i:3 * i + 3], gains[3 * i:3 * i + 3]
        innovation = g.let(sym.q[i] - zp[0])
        corrected.append([g.let(zp[k] + li[k] * innovation) for k in range(3)])
    return corrected


def eso_predict(law: ControlLaw, sym: ControlSymbols, corrected) -> list:
    """Prior of the next sample: ZOH double integrator driven by the saturated torque.
    (Not bound in the graph: the wrapper substitutes sym.tau_sat in these expressions.)"""
    b0, out = law.param("b0"), []
    for i, (z1, z2, z3) in enumerate(corrected):
        u = sym.tau_sat[i]
        out += [z1 + DT * z2 + DT ** 2 / 2 * z3 + b0[i] * DT ** 2 / 2 * u,
                z2 + DT * z3 + b0[i] * DT * u,
                z3]
    return out


def eso_next_state(law: ControlLaw, sym: ControlSymbols, corrected) -> dict:
    """The LESO fields' next values: the prediction and this sample's z3 (the gains are held)."""
    return {"z": eso_predict(law, sym, corrected), "f_hat": [zi[2] for zi in corrected]}
