"""BFASMC-NN, the paper's controller (Chen, Ding, Wu, Wu, *Aerospace* 2026, 13(4) 392,
eqs. (18)-(27)): tanh-NTSM surface, RBF estimate of the lumped disturbance, adaptive reaching
gain followed by a barrier-function gain.  Every choice the paper leaves open is item 1-11
of docs/controllers.md."""
from __future__ import annotations

from typing import NamedTuple

import sympy as sp

from .law import (
    NON_NEGATIVE,
    POSITIVE,
    SWITCH,
    ControlLaw,
    ControlSymbols,
    Field,
    between,
    clip,
    count,
)
from .parts import DT, capped, errors, held, largest, on, scalar, vector

#: Largest fraction of eps at which the barrier gain is evaluated (k <= L/BARRIER_MARGIN).
BARRIER_MARGIN = 1e-3
#: Clip of |s| inside the exponential of the reaching-phase adaptation.
EXP_CLIP = 10


class Velocity(NamedTuple):
    """Joint i's velocity error and what the surface and psi need of it (bound symbols)."""
    de: sp.Expr          # e'
    tanh: sp.Expr        # tanh(e')
    speed: sp.Expr       # |e'|
    power: sp.Expr       # |e'|^(gam - 1): |e'|^gam = speed power, sig^(2-gam)(e') = e'/power


def declare(n: int, nodes: int) -> ControlLaw:
    """The law's parameters (Table 2 and docs/controllers.md defaults) and state."""
    law = ControlLaw(
        "bfasmc_nn", "BFASMC-NN (Chen et al. 2026)",
        "s = e + lam |e'|^gam tanh(e'); tau = dM (q_d'' - psi(e') - K_s s) + W^T Phi(x) - k sw(s); "
        "k = k_hat (k_hat' = delta exp(alpha |s|) |s|) until |s| <= eps/2, then "
        "L |s|/(eps - |s|); W' = -eta (Phi s^T + sigma_w W), columns projected to ||.|| <= w_max.",
        n)
    law.params = [
        vector("lam", n, 0.05, "surface gain lambda [rad^(1-gam) s^gam]", POSITIVE),
        vector("gam", n, 1.5, "surface exponent gamma, 1 < gam < 2 [-]", between(1, 2)),
        vector("delta_m", n, 1.0 / 60.0, "nominal diagonal inertia DeltaM [kg m^2]", POSITIVE),
        scalar("psi_mode", 0, "equivalent term: 0 = sig^(2-gam)(e')/(lam gam) (B), "
               "1 = regularised exact e'/(lam max(rho, rho_min)) (A) [-]", SWITCH),
        scalar("rho_min", 1e-2, "option A: floor of rho(e') [(rad/s)^(gam-1)]", POSITIVE),
        scalar("psi_max", 200.0, "option A: clip of psi [rad/s^2]", POSITIVE),
        vector("k_s", n, 0.0, "optional linear reaching term -dM K_s s, 0 = off (not in the paper) [1/s^2]",
               NON_NEGATIVE),
        vector("delta", n, 1.0, "reaching-phase adaptation rate delta [N m/(rad s)]", NON_NEGATIVE),
        vector("alpha", n, 1.0, "reaching-phase exponential rate alpha [1/rad]", NON_NEGATIVE),
        vector("L", n, 0.1, "barrier-function gain L [N m]", NON_NEGATIVE),
        vector("eps", n, 0.005, "barrier width epsilon: |s| < eps after the switch [rad]", POSITIVE),
        vector("phi_frac", n, 0.05, "reaching-phase tanh width phi as a fraction of eps [-]", POSITIVE),
        scalar("centre_min", -1.0, "first RBF centre: c_j = linspace(centre_min, centre_max, nodes) "
               "on every normalised input [-]"),
        scalar("centre_max", 1.0, "last RBF centre [-]"),
        scalar("rbf_width", 2.0, "RBF Gaussian width b (the paper's W_i = 2); the layer needs "
               "kappa (half + h)^2 <= 67.3 in float, 688 in double, kappa = 2n/(2 b^2) (docs/controllers.md) [-]",
               POSITIVE),
        Field("x_scale", (2 * n,), "RBF input scale: x = [e; e'] ./ x_scale [rad, rad/s]",
              (0.5,) * n + (1.0,) * n, domain=POSITIVE),
        scalar("eta", 20.0, "RBF learning rate eta [N m/(rad s)]", NON_NEGATIVE),
        scalar("sigma_w", 0.0, "sigma-modification of the weight update [rad/(N m)]", NON_NEGATIVE),
        scalar("w_max", 10.0, "projection bound on each weight column's norm, > 0 [N m]", POSITIVE),
        scalar("learn_after_switch", 0, "0 = the weights learn in both phases (eq. (21)), "
               "1 = joint i's column learns only after its switch t_bar_i [-]", SWITCH),
    ]
    law.state = [
        Field("W", (nodes, n), "RBF weights W_hat (node, joint), row-major [N m]", reset=(0,) * (nodes * n)),
        Field("k_hat", (n,), "reaching-phase adaptive gain, frozen at t_bar [N m]", reset=(0,) * n),
        Field("phase", (n,), "0 = reaching phase, 1 = barrier phase (latched) [-]", reset=(0,) * n,
              kind="int"),
        Field("t_bar", (n,), "time of the switch to the barrier, -1 before it [s]", reset=(-1,) * n),
        Field("violations", (n,), "samples with |s| >= eps after the switch [-]", reset=(0,) * n,
              kind="int"),
        Field("s", (n,), "diagnostic: sliding variable of this sample [rad]", reset=(0,) * n),
        Field("k", (n,), "diagnostic: switching gain in force this sample [N m]", reset=(0,) * n),
        Field("gamma_hat", (n,), "diagnostic: NN estimate of the lumped disturbance [N m]",
              reset=(0,) * n),
    ]
    law.state.append(held("rbf_ratios", (2,), "RBF layer: exp(-2 kappa h^2), the step of the chain's "
                          "ratios, and its power nodes//2, from the first run's ratio to the second's [-]",
                          grid_ratios(law, 2 * n, nodes)))
    return law


def grid_ratios(law: ControlLaw, d: int, nodes: int) -> list:
    """The parameter-only exponentials of the layer (``diagonal_gaussians``), held in the state
    from the reset: q = exp(-2 kappa h^2), the ratio of successive ratios along a run, and
    q^(nodes//2) = exp(-2 (nodes//2) kappa h^2), the ratio of the second run's first ratio to
    the first run's (kappa = d/(2 b^2), h the spacing of the centres)."""
    *_, kappa, spacing = grid(law, d, nodes)
    kappa_h2 = kappa * spacing ** 2
    return [sp.exp(-2 * kappa_h2), sp.exp(-2 * (nodes // 2) * kappa_h2)]


def grid(law: ControlLaw, d: int, nodes: int) -> tuple:
    """The layer's centres and width as the step and the reset both use them: centre_min,
    centre_max, the width b, kappa = d/(2 b^2) and the spacing h of the centres."""
    p = law.param
    low, high, b = p("centre_min")[0], p("centre_max")[0], p("rbf_width")[0]
    return low, high, b, sp.Rational(d, 2) / b ** 2, (high - low) / (nodes - 1)


def rbf_network(law: ControlLaw, g, e, de, n: int, nodes: int):
    """Gamma_hat = W^T Phi(x) with x = [e; e'] ./ x_scale: the basis and the estimate."""
    x = [g.let(v / scale) for v, scale in zip(e + de, law.param("x_scale"))]
    basis = diagonal_gaussians(law, g, x, nodes, law.state_of("rbf_ratios"))
    W = law.state_of("W")
    gamma_hat = [g.let(sp.Add(*[W[j * n + i] * basis[j] for j in range(nodes)])) for i in range(n)]
    return basis, gamma_hat


def diagonal_gaussians(law: ControlLaw, g, x, nodes: int, ratios) -> list:
    """phi_j = exp(-|x - c_j 1|^2 / (2 b^2)) for centres c_j 1 evenly spaced on the diagonal
    (docs/controllers.md item 7), with three exponentials per step instead of one per centre.

    With m the mean of the d inputs, |x - c_j 1|^2 = |x - m 1|^2 + d (m - c_j)^2: a common
    factor, times a 1-D Gaussian of m over an even grid, whose successive ratios form a
    geometric sequence.  The grid is symmetric about its midpoint, so the nodes are found
    at distance nu = |m - midpoint| >= 0 from offsets o_k = half - k spacing, k = 0 the top,
    in two runs that each start at their node nearest nu when nu is beyond the grid: the
    upper half from the top down, the lower half from the first offset <= 0 down.  Every
    ratio of the lower run and, beyond the grid, of the upper one is < 1: no overflow, and
    a start underflows only when its whole run is below it (inside the grid each start is
    within exp(-kappa (half + spacing)^2) of the common factor, so layouts with
    kappa (half + spacing)^2 near the precision's exponent range lose nodes: runtime/rbf_layout.py
    refuses them).  Two runs halve the chain:
    node k of a run carries k ratio and k(k-1)/2 step roundings (tests/test_bfasmc_rbf.py
    bounds them).  ``ratios`` are ``grid_ratios``' two parameter-only exponentials (the law
    holds them in its state): the step q of the ratios, and q^(nodes//2), which turns the
    upper run's first ratio into the lower run's.  Node j is offset k = nodes-1-j when m is
    above the midpoint, and k = j below it (docs/controllers.md, "BFASMC-NN's RBF layer")."""
    d = len(x)
    low, high, b, kappa, spacing = grid(law, d, nodes)
    mean = g.let(sp.Add(*x) / d)
    common = g.let(sp.Add(*[(xk - mean) ** 2 for xk in x]) / (2 * b ** 2))   # |x - m 1|^2 / 2b^2
    kappa = g.let(kappa)
    half, spacing = g.let((high - low) / 2), g.let(spacing)
    above = g.let(mean - (low + high) / 2)
    nu = g.let(sp.Abs(above))
    step, jump = ratios
    split = nodes // 2

    def run(first: int, count: int, ratio) -> list:
        """chain[k] for k = first, ..., first + count - 1, from the ratio chain[first + 1] / chain[first]."""
        distance = g.let(nu - (half - first * spacing))
        values = [g.let(sp.exp(-(common + kappa * distance ** 2)))]
        for k in range(1, count):
            values.append(g.let(values[-1] * ratio))
            if k < count - 1:
                ratio = g.let(ratio * step)
        return values

    top_ratio = g.let(sp.exp(-kappa * spacing * (2 * (nu - half) + spacing)))
    chain = run(0, split, top_ratio) + run(split, nodes - split, g.let(top_ratio * jump))
    upper = above >= 0
    return [g.let(sp.Piecewise((chain[nodes - 1 - j], upper), (chain[j], True))) for j in range(nodes)]


def joint_torque(law: ControlLaw, g, sym: ControlSymbols, i: int, s, velocity: Velocity, gamma_hat) -> dict:
    """Joint i's torque and its gain schedule: the reaching phase (adaptive k_hat, tanh
    switch) until the first |s| <= eps/2, then the barrier gain (sign switch), latched."""
    p = law.param
    lam, gam, dm, ks = p("lam")[i], p("gam")[i], p("delta_m")[i], p("k_s")[i]
    delta, alpha, L, eps, phi_frac = (p(name)[i] for name in ("delta", "alpha", "L", "eps", "phi_frac"))
    psi_mode, rho_min, psi_max = p("psi_mode")[0], p("rho_min")[0], p("psi_max")[0]
    k_hat, phase = law.state_of("k_hat")[i], law.state_of("phase")[i]
    t_bar, violations = law.state_of("t_bar")[i], law.state_of("violations")[i]

    de, th, speed, power = velocity
    # sig^(2-gam)(e') = e' / |e'|^(gam-1); at e' = 0 the divisor is 1 (0, not 0/0)
    psi_b = de / (lam * gam * sp.Piecewise((power, speed > 0), (1, True)))
    rho = gam * power * sp.Abs(th) + speed * power * (1 - th ** 2)
    psi_a = clip(de / (lam * largest(rho, rho_min)), -psi_max, psi_max)
    psi = g.let(sp.Piecewise((psi_a, on(psi_mode)), (psi_b, True)))

    abs_s = g.let(sp.Abs(s))
    # the phase after this sample: latched, entered at the first |s| <= eps/2
    phase_now = g.let(sp.Piecewise((1, sp.Or(on(phase), abs_s <= eps / 2)), (0, True)))
    barrier = on(phase_now)
    a = g.let(capped(abs_s, (1 - BARRIER_MARGIN) * eps))
    k = g.let(sp.Piecewise((L * a / (eps - a), barrier), (k_hat, True)))
    sw = g.let(sp.Piecewise((sp.sign(s), barrier), (sp.tanh(s / (phi_frac * eps)), True)))
    growth = delta * sp.exp(alpha * capped(abs_s, EXP_CLIP)) * abs_s
    return {"tau": dm * (sym.ddqr[i] - psi - ks * s) + gamma_hat - k * sw,
            "k_hat": k_hat + DT * sp.Piecewise((0, barrier), (growth, True)),
            "phase": phase_now,
            "t_bar": sp.Piecewise((sym.t, sp.And(sp.Not(on(phase)), barrier)), (t_bar, True)),
            "violations": count(violations, sp.And(barrier, abs_s >= eps)),
            "k": k}


def weight_update(law: ControlLaw, g, basis, gamma_hat, s, phase_next, n: int) -> list:
    """W <- W + dt (-eta Phi s^T - eta sigma_w W), then each column's norm limited to w_max;
    with learn_after_switch = 1, joint i's column learns only in its barrier phase.

    Column i steps to kept_i W_i - moved_i Phi (kept_i = 1 - r_i sigma_w, moved_i = r_i s_i,
    r_i = dt eta while it learns, else 0), whose squared norm is
    kept_i^2 |W_i|^2 - 2 kept_i moved_i W_i.Phi + moved_i^2 |Phi|^2 with W_i.Phi = Gamma_hat_i
    already at hand: the limit is known before any stepped weight is formed, and each new
    weight is two products and a difference, (shrink_i kept_i) W_ji - (shrink_i moved_i) phi_j."""
    p = law.param
    eta, sigma_w, w_max = p("eta")[0], p("sigma_w")[0], p("w_max")[0]
    learn_after, W, nodes = p("learn_after_switch")[0], law.state_of("W"), len(basis)
    basis_norm2 = g.let(sp.Add(*[phi ** 2 for phi in basis]))
    keep, shed = [], []
    for i in range(n):
        learning = sp.Piecewise((0, sp.And(on(learn_after), sp.Not(on(phase_next[i])))), (1, True))
        rate = g.let(learning * DT * eta)
        kept, moved = g.let(1 - rate * sigma_w), g.let(rate * s[i])
        column_norm2 = sp.Add(*[W[j * n + i] ** 2 for j in range(nodes)])
        norm2 = g.let(kept ** 2 * column_norm2 - 2 * kept * moved * gamma_hat[i] + moved ** 2 * basis_norm2)
        # w_max / max(|stepped|, w_max); |stepped|^2 < 0 by rounding takes the branch of 1
        shrink = g.let(sp.Piecewise((w_max / sp.sqrt(norm2), norm2 > w_max ** 2), (1, True)))
        keep.append(g.let(shrink * kept))
        shed.append(g.let(shrink * moved))
    return [keep[i] * W[j * n + i] - shed[i] * basis[j] for j in range(nodes) for i in range(n)]


def bfasmc_nn(chain, graph, dyn, sym: ControlSymbols, nodes: int = 20) -> ControlLaw:
    n = sym.n
    law = declare(n, nodes)
    lam, gam = law.param("lam"), law.param("gam")
    g = graph
    e, de = errors(sym)
    velocities = []
    for i in range(n):
        speed = g.let(sp.Abs(de[i]))
        # one pow per joint: |e'|^gam = |e'| |e'|^(gam-1), and sig^(2-gam) divides by it
        velocities.append(Velocity(de[i], g.let(sp.tanh(de[i])), speed, g.let(speed ** (gam[i] - 1))))
    s = [g.let(e[i] + lam[i] * v.speed * v.power * v.tanh) for i, v in enumerate(velocities)]
    basis, gamma_hat = rbf_network(law, g, e, de, n, nodes)
    joints = [joint_torque(law, g, sym, i, s[i], velocities[i], gamma_hat[i]) for i in range(n)]
    law.tau = [j["tau"] for j in joints]
    law.next_state = {name: [j[name] for j in joints] for name in ("k_hat", "phase", "t_bar", "violations")}
    law.next_state = {"W": weight_update(law, g, basis, gamma_hat, s, law.next_state["phase"], n),
                      **law.next_state, "s": s, "k": [j["k"] for j in joints], "gamma_hat": gamma_hat}
    return law
