"""Computed torque, a model-based reference (not in the paper): feedback linearisation with
the derived M, C, G and F (docs/controllers.md, item 19)."""
from __future__ import annotations

from .law import NON_NEGATIVE, POSITIVE, ControlLaw, ControlSymbols
from .parts import errors, vector


def computed_torque(chain, graph, dyn, sym: ControlSymbols) -> ControlLaw:
    n = sym.n
    law = ControlLaw(
        "computed_torque", "Computed torque (derived model)",
        "tau = M(q) (q_d'' - Kd e' - Kp e) + C(q, dq) dq + G(q) + F(dq), Kp = wn^2, Kd = 2 zeta wn.",
        n)
    law.params = [vector("wn", n, 50.0, "closed-loop natural frequency [rad/s]", POSITIVE),
                  vector("zeta", n, 1.0, "closed-loop damping ratio [-]", NON_NEGATIVE)]
    wn, zeta = law.param("wn"), law.param("zeta")
    e, de = errors(sym)
    v = [sym.ddqr[i] - 2 * zeta[i] * wn[i] * de[i] - wn[i] ** 2 * e[i] for i in range(n)]
    # M v + C dq + G + F is the inverse dynamics at the acceleration v: the recursive
    # Newton-Euler form costs a fraction of the Coriolis matrix times dq.
    law.tau = dyn.inverse_dynamics(sym.dq, v)
    return law
