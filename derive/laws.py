"""The controllers of the paper arm study, as :class:`derive.control.ControlLaw` values.

Each law is a function ``name(chain, graph, dyn, sym) -> ControlLaw`` that states only its
own maths; :func:`derive.control.wrap_law` adds the sample time ``dt``, the torque limits
``tau_max``, the saturation (the law's state update sees the saturated torque
``sym.tau_sat``) and the non-finite fallback.  All gains are per-joint vectors.

* :func:`bfasmc_nn` -- BFASMC-NN, the target paper's controller (Chen, Ding, Wu, Wu,
  *Aerospace* 2026, 13(4) 392, eqs. (18)-(27));
* :func:`fntsmc_leso` -- FNTSMC-LESO, baseline [41] (Ding et al., CMES 2023);
* :func:`ladrc` -- LADRC, baseline [42] (Ding & Wu, IJAE 2019);
* :func:`computed_torque` -- a model-based reference that uses the derived M, C, G, F.

Error convention.  Every law uses e = q - q_d, e' = dq - dq_d (controllers.md section 0).  The
paper writes e = q_r - q; its surfaces and reaching laws are odd in e, so this is a sign
convention only, but the sign of the RBF weight update follows from it (hence the minus
sign below).

Choices the paper leaves open, and what is used here (controllers.md section in brackets;
"[REC]" means the recommendation of controllers.md, taken as is):

BFASMC-NN
  1. DeltaM (the diagonal nominal inertia of eq. (20)) = 1/60 kg m^2 per joint, i.e. 1/b0 of
     the LADRC baseline, so that all three controllers share one nominal input gain [REC, 4.2].
  2. Equivalent term psi(e'): option "B" (default, psi_mode = 0), the nonsingular NTSM term
     sig^(2-gamma)(e')/(lambda gamma), which is what eq. (22) prints; option "A"
     (psi_mode = 1), the regularised exact inverse clip(e'/(lambda max(rho, rho_min)),
     -psi_max, psi_max) of the tanh surface, rho_min = 1e-2, psi_max = 200 rad/s^2 [4.3].
  3. The switching gain k is in torque units: tau_sw = -k sw(s), not -DeltaM k sw(s) as
     eq. (23) may be read; otherwise L = 0.1 would be negligible [REC, 0 point 5, 4.3].
  4. sw(s) = tanh(s/phi), phi = eps/20 (parameter phi_frac = 0.05) in the reaching phase,
     sign(s) after the switch (L s/(eps - |s|) is continuous there) [REC, 4.3].
  5. Barrier width eps = 0.005 rad (the paper gives none; its Figure 3 uses 0.5 only to draw
     the function) [REC, 4.5].  Barrier k = L a/(eps - a), a = min(|s|, (1 - 1e-3) eps), so
     k <= 999 L even if |s| >= eps between samples; such samples are counted [4.5].
  6. t_bar = the first sample with |s_i| <= eps/2, per joint, latched (no re-reach mode);
     the barrier applies from that sample on; k_hat(0) = 0; exp argument clipped,
     exp(alpha min(|s|, 10)) [REC, 4.5].  k_hat integrates by forward Euler and freezes at
     t_bar.
  7. RBF network: one network with n outputs, l = 20 nodes, input x = [e; e'] ./ x_scale,
     x_scale = [0.5]*n rad + [1]*n rad/s, centres c_j = linspace(-1, 1, 20) on every input
     dimension (the diagonal layout), phi_j = exp(-||x - c_j||^2/(2 b^2)) [REC, 4.4].
  8. The paper's "W_i = 2" is read as the Gaussian width b = 2; the learning rate is
     eta = 20 (both are parameters) [REC, 4.4].  W(0) = 0 [4.4].
  9. Weight update W <- W + dt (-eta Phi s^T - eta sigma_w W), sigma_w = 0, then each column
     projected to norm <= W_max = 10 N m [REC, 3.3, 4.4].  The plain gradient law on s, not the
     Lyapunov-exact D s (which stalls when e' is small) [4.4].  The weights learn in both
     phases, as eq. (21) has it (learn_after_switch = 0).  Option learn_after_switch = 1
     (joint i's column learns only after t_bar_i) is not in the paper or controllers.md: on
     Case A the default lets the weights learn during the 0.95 rad reaching transient, far
     from the origin, and Gamma_hat is then about 10 N m near it (tests/test_laws.py).
 10. Optional linear reaching term -DeltaM K_s s, K_s = 0 (off): not in the paper [7].
 11. Order in a sample: tau from the current W and k_hat, then the updates [6.3].

FNTSMC-LESO
 12. Surface s = e + beta1 sig^gamma1(e') (the two-term NTSM, since only beta1 and gamma1
     are given) with the fast terminal reaching law -k1 s - k2 sig^rho(s) [REC, 2.2].
 13. k1 = 1000, k2 = 200, rho = 0.5, b0 = 60 (shared with LADRC) [REC, 2.2, 0 point 4].
 14. e' from the measured velocity (eso_velocity = 0), or from the observer, z2 - dq_d
     (eso_velocity = 1) [2.2].

LESO (both ESO laws)
 15. Discrete "current" ZOH ESO: predict with the saturated torque that was applied, then
     correct with y = q before computing u; all three observer poles at exp(-wo dt) [1.4].
     The state keeps the *predicted* estimate for the next sample (so the reset value
     z = (q, dq, 0) is the prior of the first sample); the corrected z3 is reported as f_hat.

LADRC
 16. Tracking ("error") form u0 = kp (q_d - z1) + kd (q_d' - z2) + q_d'' (default), or
     Gao's set-point form kp (q_d - z1) - kd z2 + q_d'' (setpoint_form = 1) [1.3].
 17. Discrete-exact gains kp = (1 - zc)^2/dt^2, kd = (1 - zc)(3 + zc)/(2 dt), zc = exp(-wc dt)
     (discrete_gains = 1, default), or the continuous kp = wc^2, kd = 2 wc (0) [1.4].
 18. wo = 300, wc = 1000, b0 = 60 as printed, although wc > wo reverses the usual rule and
     b0 = 60 is far below this arm's diag(M^-1) (about 280 to 1800): these are the paper's
     values and are reported as they behave [1.3, 1.5].

Computed torque (not in the paper; a reference)
 19. tau = M(q)(q_d'' - Kd e' - Kp e) + C(q, dq) dq + G(q) + F(dq) with the derived model,
     Kp = wn^2, Kd = 2 zeta wn, wn = 50 rad/s, zeta = 1.

Sample time: the wrapper's dt; controllers.md recommends 1e-4 s for every law [6.1].

Intermediates (s, the RBF basis, the ESO correction, ...) are bound in ``graph`` like the
dynamics' (so a law is lowered with the graph it was built on); nothing that contains
``sym.tau_sat`` is bound, so that the wrapper's substitution reaches it.
"""
from __future__ import annotations

import sympy as sp

from .control import ControlLaw, ControlSymbols, Field

#: The wrapper's sample-time symbol (``wrapped.param("dt")[0]``).
DT = sp.Symbol("p_dt_0", real=True)

#: Largest fraction of eps at which the barrier gain is evaluated (k <= L/BARRIER_MARGIN).
BARRIER_MARGIN = 1e-3
#: Clip of |s| inside the exponential of the reaching-phase adaptation.
EXP_CLIP = 10


def sig(x, a):
    """sig^a(x) = |x|^a sign(x); finite for a >= 0 (0^0 = 1 is multiplied by sign(0) = 0)."""
    return sp.Abs(x) ** a * sp.sign(x)


def _min(*args):
    # evaluate=False: sympy would otherwise compare large arguments symbolically (slow)
    return sp.Min(*args, evaluate=False)


def _max(*args):
    return sp.Max(*args, evaluate=False)


def _clip(x, low, high):
    return _min(_max(x, low), high)


def _on(flag):
    """A 0/1 parameter or state flag as a condition."""
    return flag > sp.Rational(1, 2)


def _vector(name: str, n: int, value, doc: str) -> Field:
    return Field(name, (n,), doc, (float(value),) * n)


def _scalar(name: str, value, doc: str) -> Field:
    return Field(name, (), doc, (float(value),))


def _errors(sym: ControlSymbols):
    e = [q - r for q, r in zip(sym.q, sym.qr)]
    de = [dq - dr for dq, dr in zip(sym.dq, sym.dqr)]
    return e, de


# ---- linear extended state observer (controllers.md sections 1.2 and 1.4) -------------------

def _eso_fields(sym: ControlSymbols) -> list[Field]:
    n, reset = sym.n, []
    for i in range(n):
        reset += [sym.q[i], sym.dq[i], 0]
    return [Field("z", (n, 3), "LESO estimate per joint, predicted for the next sample: "
                  "z1 [rad], z2 [rad/s], z3 total disturbance [rad/s^2]", reset=tuple(reset)),
            Field("f_hat", (n,), "diagnostic: corrected total-disturbance estimate z3 of "
                  "this sample [rad/s^2]", reset=(0,) * n)]


def _eso_correct(law: ControlLaw, sym: ControlSymbols, g):
    """The ESO estimates of this sample: the stored prediction corrected with y = q,
    gains of the current form with the triple observer pole at exp(-wo dt)."""
    z, wo = law.state_of("z"), law.param("wo")
    corrected = []
    for i in range(sym.n):
        zp = z[3 * i:3 * i + 3]
        bz = g.let(sp.exp(-wo[i] * DT))
        gains = (1 - bz ** 3, 3 * (1 - bz) ** 2 * (1 + bz) / (2 * DT), (1 - bz) ** 3 / DT ** 2)
        innovation = g.let(sym.q[i] - zp[0])
        corrected.append([g.let(zp[k] + gains[k] * innovation) for k in range(3)])
    return corrected


def _eso_predict(law: ControlLaw, sym: ControlSymbols, corrected) -> list:
    """Prior of the next sample: ZOH double integrator driven by the saturated torque.
    (Not bound in the graph: the wrapper substitutes sym.tau_sat in these expressions.)"""
    b0, out = law.param("b0"), []
    for i, (z1, z2, z3) in enumerate(corrected):
        u = sym.tau_sat[i]
        out += [z1 + DT * z2 + DT ** 2 / 2 * z3 + b0[i] * DT ** 2 / 2 * u,
                z2 + DT * z3 + b0[i] * DT * u,
                z3]
    return out


# ---- BFASMC-NN ---------------------------------------------------------------------------

def bfasmc_nn(chain, graph, dyn, sym: ControlSymbols, nodes: int = 20) -> ControlLaw:
    """BFASMC-NN: tanh-NTSM surface, RBF estimate of the lumped disturbance, adaptive
    reaching gain followed by a barrier-function gain (controllers.md section 4)."""
    n, l = sym.n, nodes
    law = ControlLaw(
        "bfasmc_nn", "BFASMC-NN (Chen et al. 2026)",
        "s = e + lam |e'|^gam tanh(e'); tau = dM (q_d'' - psi(e') - K_s s) + W^T Phi(x) - k sw(s); "
        "k = k_hat (k_hat' = delta exp(alpha |s|) |s|) until |s| <= eps/2, then "
        "L |s|/(eps - |s|); W' = -eta (Phi s^T + sigma_w W), columns projected to ||.|| <= w_max.",
        n)
    law.params = [
        _vector("lam", n, 0.05, "surface gain lambda [rad^(1-gam) s^gam]"),
        _vector("gam", n, 1.5, "surface exponent gamma, 1 < gam < 2 [-]"),
        _vector("delta_m", n, 1.0 / 60.0, "nominal diagonal inertia DeltaM [kg m^2]"),
        _scalar("psi_mode", 0, "equivalent term: 0 = sig^(2-gam)(e')/(lam gam) (B), "
                "1 = regularised exact e'/(lam max(rho, rho_min)) (A) [-]"),
        _scalar("rho_min", 1e-2, "option A: floor of rho(e') [(rad/s)^(gam-1)]"),
        _scalar("psi_max", 200.0, "option A: clip of psi [rad/s^2]"),
        _vector("k_s", n, 0.0, "optional linear reaching term -dM K_s s, 0 = off (not in the paper) [1/s^2]"),
        _vector("delta", n, 1.0, "reaching-phase adaptation rate delta [N m/(rad s)]"),
        _vector("alpha", n, 1.0, "reaching-phase exponential rate alpha [1/rad]"),
        _vector("L", n, 0.1, "barrier-function gain L [N m]"),
        _vector("eps", n, 0.005, "barrier width epsilon: |s| < eps after the switch [rad]"),
        _vector("phi_frac", n, 0.05, "reaching-phase tanh width phi as a fraction of eps [-]"),
        Field("centres", (l,), "RBF centres c_j, the same on every normalised input [-]",
              tuple(-1.0 + 2.0 * j / (l - 1) for j in range(l))),
        _scalar("rbf_width", 2.0, "RBF Gaussian width b (the paper's W_i = 2) [-]"),
        Field("x_scale", (2 * n,), "RBF input scale: x = [e; e'] ./ x_scale [rad, rad/s]",
              (0.5,) * n + (1.0,) * n),
        _scalar("eta", 20.0, "RBF learning rate eta [N m/(rad s)]"),
        _scalar("sigma_w", 0.0, "sigma-modification of the weight update [rad/(N m)]"),
        _scalar("w_max", 10.0, "projection bound on each weight column's norm, > 0 [N m]"),
        _scalar("learn_after_switch", 0, "0 = the weights learn in both phases (eq. (21)), "
                "1 = joint i's column learns only after its switch t_bar_i [-]"),
    ]
    law.state = [
        Field("W", (l, n), "RBF weights W_hat (node, joint), row-major [N m]", reset=(0,) * (l * n)),
        Field("k_hat", (n,), "reaching-phase adaptive gain, frozen at t_bar [N m]", reset=(0,) * n),
        Field("phase", (n,), "0 = reaching phase, 1 = barrier phase (latched) [-]", reset=(0,) * n),
        Field("t_bar", (n,), "time of the switch to the barrier, -1 before it [s]", reset=(-1,) * n),
        Field("violations", (n,), "samples with |s| >= eps after the switch [-]", reset=(0,) * n),
        Field("s", (n,), "diagnostic: sliding variable of this sample [rad]", reset=(0,) * n),
        Field("k", (n,), "diagnostic: switching gain in force this sample [N m]", reset=(0,) * n),
        Field("gamma_hat", (n,), "diagnostic: NN estimate of the lumped disturbance [N m]",
              reset=(0,) * n),
    ]
    p = law.param
    lam, gam, dm, ks = p("lam"), p("gam"), p("delta_m"), p("k_s")
    delta, alpha, L, eps, phi_frac = p("delta"), p("alpha"), p("L"), p("eps"), p("phi_frac")
    psi_mode, rho_min, psi_max = p("psi_mode")[0], p("rho_min")[0], p("psi_max")[0]
    centres, b, x_scale = p("centres"), p("rbf_width")[0], p("x_scale")
    eta, sigma_w, w_max = p("eta")[0], p("sigma_w")[0], p("w_max")[0]
    learn_after = p("learn_after_switch")[0]
    W, k_hat, phase = law.state_of("W"), law.state_of("k_hat"), law.state_of("phase")
    t_bar, violations = law.state_of("t_bar"), law.state_of("violations")

    g = graph
    e, de = _errors(sym)
    s = [g.let(e[i] + lam[i] * sp.Abs(de[i]) ** gam[i] * sp.tanh(de[i])) for i in range(n)]

    # RBF network: Gamma_hat = W^T Phi(x), x = [e; e'] ./ x_scale
    x = [g.let(v / scale) for v, scale in zip(e + de, x_scale)]
    basis = [g.let(sp.exp(-sp.Add(*[(xd - c) ** 2 for xd in x]) / (2 * b ** 2))) for c in centres]
    gamma_hat = [g.let(sp.Add(*[W[j * n + i] * basis[j] for j in range(l)])) for i in range(n)]

    tau, k_next, phase_next, t_bar_next, viol_next, k_force = [], [], [], [], [], []
    for i in range(n):
        th = g.let(sp.tanh(de[i]))
        psi_b = sig(de[i], 2 - gam[i]) / (lam[i] * gam[i])
        rho = gam[i] * sp.Abs(de[i]) ** (gam[i] - 1) * sp.Abs(th) + sp.Abs(de[i]) ** gam[i] * (1 - th ** 2)
        psi_a = _clip(de[i] / (lam[i] * _max(rho, rho_min)), -psi_max, psi_max)
        psi = g.let(sp.Piecewise((psi_a, _on(psi_mode)), (psi_b, True)))

        abs_s = g.let(sp.Abs(s[i]))
        # the phase after this sample: latched, entered at the first |s| <= eps/2
        phase_now = g.let(sp.Piecewise((1, sp.Or(_on(phase[i]), abs_s <= eps[i] / 2)), (0, True)))
        barrier = _on(phase_now)
        a = g.let(_min(abs_s, (1 - BARRIER_MARGIN) * eps[i]))
        k = g.let(sp.Piecewise((L[i] * a / (eps[i] - a), barrier), (k_hat[i], True)))
        sw = g.let(sp.Piecewise((sp.sign(s[i]), barrier), (sp.tanh(s[i] / (phi_frac[i] * eps[i])), True)))
        tau.append(dm[i] * (sym.ddqr[i] - psi - ks[i] * s[i]) + gamma_hat[i] - k * sw)

        growth = delta[i] * sp.exp(alpha[i] * _min(abs_s, EXP_CLIP)) * abs_s
        k_next.append(k_hat[i] + DT * sp.Piecewise((0, barrier), (growth, True)))
        phase_next.append(phase_now)
        t_bar_next.append(sp.Piecewise((sym.t, sp.And(sp.Not(_on(phase[i])), barrier)), (t_bar[i], True)))
        viol_next.append(violations[i] + sp.Piecewise((1, sp.And(barrier, abs_s >= eps[i])), (0, True)))
        k_force.append(k)

    # W <- W + dt (-eta Phi s^T - eta sigma_w W), then each column's norm limited to w_max;
    # with learn_after_switch = 1, joint i's column learns only in its barrier phase
    learning = [g.let(sp.Piecewise((0, sp.And(_on(learn_after), sp.Not(_on(phase_next[i])))), (1, True)))
                for i in range(n)]
    stepped = [g.let(W[j * n + i]
                     + learning[i] * DT * (-eta * basis[j] * s[i] - eta * sigma_w * W[j * n + i]))
               for j in range(l) for i in range(n)]
    shrink = []
    for i in range(n):
        norm = g.let(sp.sqrt(sp.Add(*[stepped[j * n + i] ** 2 for j in range(l)])))
        shrink.append(g.let(w_max / _max(norm, w_max)))
    W_next = [stepped[j * n + i] * shrink[i] for j in range(l) for i in range(n)]

    law.tau = tau
    law.next_state = {"W": W_next, "k_hat": k_next, "phase": phase_next, "t_bar": t_bar_next,
                      "violations": viol_next, "s": s, "k": k_force, "gamma_hat": gamma_hat}
    return law


# ---- FNTSMC-LESO ---------------------------------------------------------------------------

def fntsmc_leso(chain, graph, dyn, sym: ControlSymbols) -> ControlLaw:
    """FNTSMC-LESO [41]: NTSM surface, fast terminal reaching law, LESO disturbance
    compensation (controllers.md section 2.2)."""
    n = sym.n
    law = ControlLaw(
        "fntsmc_leso", "FNTSMC-LESO (Ding et al. 2023, ref. [41])",
        "s = e + beta1 sig^gamma1(e'); u = (q_d'' - z3 - sig^(2-gamma1)(e')/(beta1 gamma1) "
        "- k1 s - k2 sig^rho(s))/b0; discrete current-form LESO on y = q.",
        n)
    law.params = [
        _vector("beta1", n, 0.05, "surface gain beta1 [rad^(1-gamma1) s^gamma1]"),
        _vector("gamma1", n, 1.5, "surface exponent gamma1, 1 < gamma1 < 2 [-]"),
        _vector("k1", n, 1000.0, "linear reaching gain k1 [1/s^2]"),
        _vector("k2", n, 200.0, "terminal reaching gain k2 [rad^(1-rho) s^-2]"),
        _vector("rho", n, 0.5, "terminal reaching exponent rho, 0 < rho < 1 [-]"),
        _vector("b0", n, 60.0, "nominal input gain b0 [rad/(s^2 N m)]"),
        _vector("wo", n, 300.0, "LESO bandwidth omega_o [rad/s]"),
        _scalar("eso_velocity", 0, "e' from 0 = measured dq, 1 = LESO z2 [-]"),
    ]
    law.state = _eso_fields(sym) + [
        Field("s", (n,), "diagnostic: sliding variable of this sample [rad]", reset=(0,) * n)]
    p = law.param
    beta1, gamma1, k1, k2, rho, b0 = p("beta1"), p("gamma1"), p("k1"), p("k2"), p("rho"), p("b0")
    use_z2 = _on(p("eso_velocity")[0])

    g = graph
    z = _eso_correct(law, sym, g)
    e, measured = _errors(sym)
    tau, s_all = [], []
    for i in range(n):
        de = g.let(sp.Piecewise((z[i][1] - sym.dqr[i], use_z2), (measured[i], True)))
        s = g.let(e[i] + beta1[i] * sig(de, gamma1[i]))
        u0 = (sym.ddqr[i] - z[i][2] - sig(de, 2 - gamma1[i]) / (beta1[i] * gamma1[i])
              - k1[i] * s - k2[i] * sig(s, rho[i]))
        tau.append(u0 / b0[i])
        s_all.append(s)
    law.tau = tau
    law.next_state = {"z": _eso_predict(law, sym, z), "f_hat": [zi[2] for zi in z], "s": s_all}
    return law


# ---- LADRC ------------------------------------------------------------------------------

def ladrc(chain, graph, dyn, sym: ControlSymbols) -> ControlLaw:
    """LADRC [42]: per-joint LESO and PD law on the estimates (controllers.md sections
    1.3 and 1.4)."""
    n = sym.n
    law = ControlLaw(
        "ladrc", "LADRC (Ding & Wu 2019, ref. [42])",
        "u = (kp (q_d - z1) + kd (q_d' - z2) + q_d'' - z3)/b0 (set-point form: -kd z2 instead "
        "of kd (q_d' - z2)); discrete current-form LESO on y = q.",
        n)
    law.params = [
        _vector("wo", n, 300.0, "LESO bandwidth omega_o [rad/s]"),
        _vector("wc", n, 1000.0, "controller bandwidth omega_c [rad/s]"),
        _vector("b0", n, 60.0, "nominal input gain b0 [rad/(s^2 N m)]"),
        _scalar("setpoint_form", 0, "0 = error form kd (q_d' - z2), 1 = set-point form -kd z2 [-]"),
        _scalar("discrete_gains", 1, "1 = discrete-exact kp, kd (poles at exp(-wc dt)), "
                "0 = kp = wc^2, kd = 2 wc [-]"),
    ]
    law.state = _eso_fields(sym)
    p = law.param
    wc, b0 = p("wc"), p("b0")
    setpoint, exact = _on(p("setpoint_form")[0]), _on(p("discrete_gains")[0])

    g = graph
    z = _eso_correct(law, sym, g)
    tau = []
    for i in range(n):
        zc = g.let(sp.exp(-wc[i] * DT))
        kp = g.let(sp.Piecewise(((1 - zc) ** 2 / DT ** 2, exact), (wc[i] ** 2, True)))
        kd = g.let(sp.Piecewise(((1 - zc) * (3 + zc) / (2 * DT), exact), (2 * wc[i], True)))
        velocity = sp.Piecewise((-z[i][1], setpoint), (sym.dqr[i] - z[i][1], True))
        u0 = kp * (sym.qr[i] - z[i][0]) + kd * velocity + sym.ddqr[i]
        tau.append((u0 - z[i][2]) / b0[i])
    law.tau = tau
    law.next_state = {"z": _eso_predict(law, sym, z), "f_hat": [zi[2] for zi in z]}
    return law


# ---- computed torque --------------------------------------------------------------------

def computed_torque(chain, graph, dyn, sym: ControlSymbols) -> ControlLaw:
    """Model-based reference: feedback linearisation with the derived M, C, G and F."""
    n = sym.n
    law = ControlLaw(
        "computed_torque", "Computed torque (derived model)",
        "tau = M(q) (q_d'' - Kd e' - Kp e) + C(q, dq) dq + G(q) + F(dq), Kp = wn^2, Kd = 2 zeta wn.",
        n)
    law.params = [_vector("wn", n, 50.0, "closed-loop natural frequency [rad/s]"),
                  _vector("zeta", n, 1.0, "closed-loop damping ratio [-]")]
    wn, zeta = law.param("wn"), law.param("zeta")
    e, de = _errors(sym)
    v = [sym.ddqr[i] - 2 * zeta[i] * wn[i] * de[i] - wn[i] ** 2 * e[i] for i in range(n)]
    # M v + C dq + G + F is the inverse dynamics at the acceleration v: the recursive
    # Newton-Euler form costs a fraction of the Coriolis matrix times dq.
    law.tau = dyn.inverse_dynamics(sym.dq, v)
    return law


def all_laws(chain, graph, dyn, sym: ControlSymbols) -> list[ControlLaw]:
    return [law(chain, graph, dyn, sym) for law in (bfasmc_nn, fntsmc_leso, ladrc, computed_torque)]
