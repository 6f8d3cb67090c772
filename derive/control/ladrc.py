"""LADRC, baseline [42] of the paper (Ding & Wu, IJAE 2019): per-joint LESO and a PD law on
the estimates.  Choices: docs/controllers.md, items 15-18."""
from __future__ import annotations

import sympy as sp

from .law import POSITIVE, SWITCH, ControlLaw, ControlSymbols
from .parts import DT, eso_correct, eso_fields, eso_next_state, held, on, scalar, vector


def ladrc(chain, graph, dyn, sym: ControlSymbols) -> ControlLaw:
    n = sym.n
    law = ControlLaw(
        "ladrc", "LADRC (Ding & Wu 2019, ref. [42])",
        "u = (kp (q_d - z1) + kd (q_d' - z2) + q_d'' - z3)/b0 (set-point form: -kd z2 instead "
        "of kd (q_d' - z2)); discrete current-form LESO on y = q.",
        n)
    law.params = [
        vector("wo", n, 300.0, "LESO bandwidth omega_o [rad/s]", POSITIVE),
        vector("wc", n, 1000.0, "controller bandwidth omega_c [rad/s]", POSITIVE),
        vector("b0", n, 60.0, "nominal input gain b0 [rad/(s^2 N m)]", POSITIVE),
        scalar("setpoint_form", 0, "0 = error form kd (q_d' - z2), 1 = set-point form -kd z2 [-]", SWITCH),
        scalar("discrete_gains", 1, "1 = discrete-exact kp, kd (poles at exp(-wc dt)), "
               "0 = kp = wc^2, kd = 2 wc [-]", SWITCH),
    ]
    p = law.param
    wc, b0 = p("wc"), p("b0")
    setpoint, exact = on(p("setpoint_form")[0]), on(p("discrete_gains")[0])
    g = graph
    law.state = eso_fields(law, sym, g) + [
        held("pd_gains", (n, 2), "PD gains on the estimates per joint: kp [1/s^2], kd [1/s]",
             [k for i in range(n) for k in pd_gains(g, wc[i], exact)])]
    gains = law.state_of("pd_gains")
    z = eso_correct(law, sym, g)
    tau = []
    for i in range(n):
        kp, kd = gains[2 * i], gains[2 * i + 1]
        # one expression for both forms, so the torque clip does not compute it twice
        velocity = sp.Piecewise((0, setpoint), (sym.dqr[i], True)) - z[i][1]
        u0 = kp * (sym.qr[i] - z[i][0]) + kd * velocity + sym.ddqr[i]
        tau.append(g.let((u0 - z[i][2]) / b0[i]))   # named: the clip compares it twice
    law.tau = tau
    law.next_state = eso_next_state(law, sym, z)
    return law


def pd_gains(g, wc, exact):
    """kp, kd with the closed-loop poles at exp(-wc dt) (discrete-exact), or wc^2, 2 wc."""
    zc = g.let(sp.exp(-wc * DT))
    return (sp.Piecewise(((1 - zc) ** 2 / DT ** 2, exact), (wc ** 2, True)),
            sp.Piecewise(((1 - zc) * (3 + zc) / (2 * DT), exact), (2 * wc, True)))
