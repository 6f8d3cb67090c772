"""FNTSMC-LESO, baseline [41] of the paper (Ding et al., CMES 2023): NTSM surface, fast
terminal reaching law, LESO disturbance compensation.  Choices: docs/controllers.md,
items 12-15."""
from __future__ import annotations

import sympy as sp

from .law import (
    NON_NEGATIVE,
    POSITIVE,
    SWITCH,
    ControlLaw,
    ControlSymbols,
    Field,
    between,
)
from .parts import (
    errors,
    eso_correct,
    eso_fields,
    eso_next_state,
    on,
    scalar,
    sig,
    vector,
)


def fntsmc_leso(chain, graph, dyn, sym: ControlSymbols) -> ControlLaw:
    n = sym.n
    law = ControlLaw(
        "fntsmc_leso", "FNTSMC-LESO (Ding et al. 2023, ref. [41])",
        "s = e + beta1 sig^gamma1(e'); u = (q_d'' - z3 - sig^(2-gamma1)(e')/(beta1 gamma1) "
        "- k1 s - k2 sig^rho(s))/b0; discrete current-form LESO on y = q.",
        n)
    law.params = [
        vector("beta1", n, 0.05, "surface gain beta1 [rad^(1-gamma1) s^gamma1]", POSITIVE),
        vector("gamma1", n, 1.5, "surface exponent gamma1, 1 < gamma1 < 2 [-]", between(1, 2)),
        vector("k1", n, 1000.0, "linear reaching gain k1 [1/s^2]", NON_NEGATIVE),
        vector("k2", n, 200.0, "terminal reaching gain k2 [rad^(1-rho) s^-2]", NON_NEGATIVE),
        vector("rho", n, 0.5, "terminal reaching exponent rho, 0 < rho < 1 [-]", between(0, 1)),
        vector("b0", n, 60.0, "nominal input gain b0 [rad/(s^2 N m)]", POSITIVE),
        vector("wo", n, 300.0, "LESO bandwidth omega_o [rad/s]", POSITIVE),
        scalar("eso_velocity", 0, "e' from 0 = measured dq, 1 = LESO z2 [-]", SWITCH),
    ]
    law.state = eso_fields(law, sym, graph) + [
        Field("s", (n,), "diagnostic: sliding variable of this sample [rad]", reset=(0,) * n)]
    p = law.param
    beta1, gamma1, k1, k2, rho, b0 = p("beta1"), p("gamma1"), p("k1"), p("k2"), p("rho"), p("b0")
    use_z2 = on(p("eso_velocity")[0])

    g = graph
    z = eso_correct(law, sym, g)
    e, measured = errors(sym)
    tau, s_all = [], []
    for i in range(n):
        de = g.let(sp.Piecewise((z[i][1] - sym.dqr[i], use_z2), (measured[i], True)))
        s = g.let(e[i] + beta1[i] * sig(de, gamma1[i]))
        u0 = (sym.ddqr[i] - z[i][2] - sig(de, 2 - gamma1[i]) / (beta1[i] * gamma1[i])
              - k1[i] * s - k2[i] * sig(s, rho[i]))
        tau.append(u0 / b0[i])
        s_all.append(s)
    law.tau = tau
    law.next_state = {**eso_next_state(law, sym, z), "s": s_all}
    return law
