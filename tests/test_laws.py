"""The controllers of derive/control/ (through the law registry) at the sympy level, in closed loop.

Each law is wrapped by :func:`derive.control.law.wrap_law` (saturation, non-finite fallback),
lambdified (the graph definitions it uses first, then one CSE) and run at a fixed sample
time against a plant that owes nothing to the derivation: Pinocchio's forward dynamics
(tests/reference.py), RK4 with the torque held over the step (ZOH), one RK4 step per
controller sample.

Case A (paper, Section 5): q_d = (sin(pi t), cos(pi t)) rad, q(0) = (2.8, 2.8) deg,
dq(0) = 0, Gaussian torque noise of standard deviation 0.15 N m, drawn anew at every sample
(seeded) and held over it.  Runs last 3 s at dt = 1e-4 s; "steady" means t >= 1 s.

What the closed loops show (numbers in the assertion messages and the module's report):

* LADRC with the paper's (wo, wc, b0) = (300, 1000, 60) sits on its torque limits for
  almost the whole run on this arm: diag(M(q)^-1) is 280 to 1800, i.e. 5 to 30 times b0,
  outside the b/b0 range of about [0.22, 4.8] where that loop is stable (controllers.md
  1.5, paper-notes.md).  Only what is robust is tested: finite, within the limits, no fault.
  Even on a plant that matches b0 exactly (q'' = 60 tau + f), LADRC does not recover from
  Case A's 0.95 rad initial error: +-2 N m is only +-120 rad/s^2 there, and the saturated
  high-gain PD (kp ~ 9e5) settles into a limit cycle on the limits (joint 2).
* BFASMC-NN with the controllers.md defaults keeps |e| near eps, but during the 0.95 rad
  reaching transient of joint 2 its RBF weights learn far from the origin, so Gamma_hat is
  about 10 N m once the errors are small (5x the torque limit); the barrier then works
  against it with |s| close to eps, the sampled barrier is violated and the torque
  chatters between the limits.  learn_after_switch = 1 avoids it (tested below).
"""
from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import pytest
import sympy as sp
from support.numeric import rk4_step
from support.reference import PinocchioReference
from sympy.printing.numpy import NumPyPrinter
from sympy.printing.pycode import PythonCodePrinter
from talon_robotics.derive.control import registry
from talon_robotics.derive.control.law import ControlSymbols, IsFinite, LawError, check, wrap_law
from talon_robotics.derive.control.parts import DT as DT_SYMBOL
from talon_robotics.derive.input.robot import DEFAULT_ROBOT, load_robot
from talon_robotics.derive.mechanics.chain import chain_from_robot
from talon_robotics.derive.mechanics.dynamics import Dynamics
from talon_robotics.derive.mechanics.graph import Graph

ROBOT = load_robot(DEFAULT_ROBOT)
N = ROBOT.dof
LIMITS = [j.limits.torque for j in ROBOT.joints]
DT = 1e-4
CASE_A_Q0 = np.radians([2.8, 2.8])
NOISE = 0.15
LAW_NAMES = [entry.name for entry in registry.laws()]
WRAPPER_FIELDS = {"dt", "tau_max", "tau_prev", "faults"}


# ---- lambdified laws ----------------------------------------------------------------------

class _MathPrinter(PythonCodePrinter):
    def _print_IsFinite(self, expr):
        return f"isfinite({self._print(expr.args[0])})"


class _NumpyPrinter(NumPyPrinter):
    def _print_IsFinite(self, expr):
        return f"numpy.isfinite({self._print(expr.args[0])})"


MODULES = {
    "math": ([{"isfinite": math.isfinite, "math": math}, "math"], _MathPrinter),
    "numpy": (["numpy", {"functools": functools}], _NumpyPrinter),
}


def graph_definitions(graph: Graph, exprs) -> list:
    """The graph definitions the expressions need, in the graph's (dependency) order."""
    needed, stack = set(), [sp.sympify(e) for e in exprs]
    while stack:
        for a in stack.pop().free_symbols:
            if a in graph.definitions and a not in needed:
                needed.add(a)
                stack.append(graph.definitions[a])
    return [(s, e) for s, e in graph.definitions.items() if s in needed]


class Compiled:
    """One wrapped law as numerical functions; parameters and state are flat lists."""

    def __init__(self, law, graph: Graph, sym: ControlSymbols, module: str):
        modules, printer = MODULES[module]
        self.law = law
        self.param_symbols = [s for f in law.params for s in law.param(f.name)]
        self.state_symbols = [s for f in law.state for s in law.state_of(f.name)]
        self.slices, k = {}, 0
        for f in law.state:
            self.slices[f.name] = (slice(k, k + f.size), f.shape)
            k += f.size
        self.inputs = sym.q + sym.dq + sym.qr + sym.dqr + sym.ddqr + [sym.t]
        outputs = list(law.tau) + [e for f in law.state for e in law.next_state[f.name]]

        def cse(exprs):
            replacements, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("_c"))
            return graph_definitions(graph, exprs) + replacements, reduced

        self._step = sp.lambdify([self.state_symbols, self.param_symbols, self.inputs], outputs,
                                 modules=modules, printer=printer, cse=cse)
        resets = [sp.sympify(e) for f in law.state for e in f.reset]
        self._reset = sp.lambdify([self.param_symbols, sym.q, sym.dq], resets,
                                  modules=modules, printer=printer, cse=cse)

    def params(self, **overrides) -> list[float]:
        values = []
        for f in self.law.params:
            v = np.asarray(overrides.get(f.name, f.default), dtype=float)
            values += [float(x) for x in np.broadcast_to(v.reshape(-1) if v.ndim else v, (f.size,))]
        assert not set(overrides) - {f.name for f in self.law.params}, "unknown parameter"
        return values

    def reset(self, p, q, dq) -> list[float]:
        return [float(x) for x in self._reset(p, list(q), list(dq))]

    def step(self, state, p, q, dq, qr, dqr, ddqr, t):
        out = self._step(state, p, [*q, *dq, *qr, *dqr, *ddqr, t])
        return np.array([float(x) for x in out[:N]]), [float(x) for x in out[N:]]

    def field(self, state, name) -> np.ndarray:
        where, shape = self.slices[name]
        return np.array(state[where], dtype=float).reshape(shape)

    def with_field(self, state, name, values) -> list[float]:
        where, _ = self.slices[name]
        state = list(state)
        state[where] = [float(x) for x in np.ravel(values)]
        return state


@functools.lru_cache(maxsize=None)
def derivation():
    sym = ControlSymbols(N)
    chain, graph = chain_from_robot(ROBOT), Graph()
    dyn = Dynamics(graph, chain, sym.q)
    return sym, chain, graph, dyn, [entry.build(chain, graph, dyn, sym) for entry in registry.laws()]


@functools.lru_cache(maxsize=None)
def compiled(name: str, module: str = "math") -> Compiled:
    sym, _, graph, _, raw = derivation()
    law = next(law for law in raw if law.name == name)
    return Compiled(wrap_law(law, sym, LIMITS, DT), graph, sym, module)


# ---- plants and references ---------------------------------------------------------------

REFERENCE = PinocchioReference(ROBOT)


def arm_step(q, dq, tau, h):
    """One RK4 step of the Pinocchio arm, torque held."""
    return rk4_step(REFERENCE.forward_dynamics, q, dq, tau, h)


def double_integrator(b, f):
    """q'' = b tau + f per joint, stepped exactly under ZOH."""
    b, f = np.asarray(b, float), np.asarray(f, float)

    def step(q, dq, tau, h):
        a = b * tau + f
        return q + h * dq + h * h / 2 * a, dq + h * a
    return step


def case_a(t):
    s, c, w = math.sin(math.pi * t), math.cos(math.pi * t), math.pi
    return np.array([s, c]), np.array([w * c, -w * s]), np.array([-w * w * s, -w * w * c])


def hold(qd):
    qd = np.asarray(qd, float)
    return lambda t: (qd, np.zeros(N), np.zeros(N))


def simulate(ctl: Compiled, seconds, reference=case_a, q0=CASE_A_Q0, noise=0.0, disturbance=None,
             plant=arm_step, seed=1, record=(), **overrides):
    rng = np.random.default_rng(seed)
    p = ctl.params(**overrides)
    steps = int(round(seconds / DT))
    q, dq = np.array(q0, float), np.zeros(N)
    state = ctl.reset(p, q, dq)
    out = {"t": np.arange(steps) * DT, "e": np.zeros((steps, N)), "tau": np.zeros((steps, N)),
           "dq": np.zeros((steps + 1, N)), **{name: [] for name in record}}
    out["dq"][0] = dq
    for k in range(steps):
        t = k * DT
        qr, dqr, ddqr = reference(t)
        tau, state = ctl.step(state, p, q, dq, qr, dqr, ddqr, t)
        out["e"][k], out["tau"][k] = q - qr, tau
        for name in record:
            out[name].append(ctl.field(state, name))
        d = noise * rng.standard_normal(N) if noise else np.zeros(N)
        if disturbance is not None:
            d = d + disturbance(t)
        q, dq = plant(q, dq, tau + d, DT)
        out["dq"][k + 1] = dq
    for name in record:
        out[name] = np.array(out[name])
    out["state"] = state
    return out


def steady_rmse(run, t0=1.0):
    m = run["t"] >= t0
    return np.sqrt(np.mean(run["e"][m] ** 2, axis=0))


def describe(run, t0=1.0):
    m = run["t"] >= t0
    saturated = np.mean(np.abs(run["tau"]) >= np.array(LIMITS) - 1e-12, axis=0)
    return (f"RMSE(t>={t0} s) {steady_rmse(run, t0)} rad, "
            f"max|e|(t>={t0} s) {np.abs(run['e'][m]).max(0)} rad, "
            f"peak |tau| {np.abs(run['tau']).max(0)} N m, saturated {100 * saturated} % of samples")


def case_a_run(name: str, noise: float = NOISE):
    return _case_a_run(name, float(noise))


@functools.lru_cache(maxsize=None)
def _case_a_run(name: str, noise: float):
    record = ("k_hat", "phase", "t_bar", "violations", "s") if name == "bfasmc_nn" else ()
    return simulate(compiled(name), 3.0, noise=noise, record=record)


# ---- the laws as data --------------------------------------------------------------------

def test_all_laws_in_order_with_well_formed_fields():
    sym, _, graph, _, raw = derivation()
    assert [law.name for law in raw] == LAW_NAMES
    for law in raw:
        assert law.n == N and len(law.tau) == N
        names = [f.name for f in law.params + law.state]
        assert len(names) == len(set(names)), law.name
        assert not WRAPPER_FIELDS & set(names), law.name
        for f in law.params + law.state:
            assert f.name.isidentifier() and f.name.isascii(), f.name
            assert "[" in f.doc and "]" in f.doc, f"{law.name}.{f.name}: the doc states no unit"
        for f in law.params:
            assert len(f.default) == f.size and all(math.isfinite(float(x)) for x in f.default)
        # the wrapper's dt too: the LESO and PD gains held in the state are functions of it
        allowed_reset = set(sym.q + sym.dq) | {s for f in law.params for s in law.param(f.name)} | {DT_SYMBOL}
        for f in law.state:
            assert len(f.reset) == f.size
            # a held field has no update of its own: wrap_law carries it unchanged
            assert f.held or len(law.next_state[f.name]) == f.size, f"{law.name}.{f.name}"
            for r in f.reset:   # graph-bound subterms (held gains) resolved to what they read
                definitions = graph_definitions(graph, [r])
                read = set().union(sp.sympify(r).free_symbols, *(e.free_symbols for _, e in definitions))
                assert read - {s for s, _ in definitions} <= allowed_reset, f"{law.name}.{f.name}"
        assert set(law.next_state) == {f.name for f in law.state if not f.held}


PRINTABLE = (sp.Abs, sp.sign, sp.tanh, sp.exp, sp.sin, sp.cos, sp.Min, sp.Max, sp.Piecewise, IsFinite)


def test_expressions_use_only_functions_that_print_in_c_and_python():
    sym, _, graph, _, raw = derivation()
    for law in raw:
        wrapped = wrap_law(law, sym, LIMITS, DT)
        exprs = list(wrapped.tau) + [e for v in wrapped.next_state.values() for e in v]
        exprs += [e for _, e in graph_definitions(graph, exprs)]
        for expr in exprs:
            for node in sp.preorder_traversal(sp.sympify(expr)):
                if isinstance(node, sp.Function):
                    assert isinstance(node, PRINTABLE), f"{law.name}: {type(node).__name__}"
                assert node not in (sp.nan, sp.zoo, sp.oo, -sp.oo), law.name


# ---- BFASMC-NN ---------------------------------------------------------------------------

@pytest.mark.parametrize("eps, L", [(0.5, 0.1), (0.005, 0.1)], ids=["figure3", "default"])
def test_barrier_gain_grows_without_bound_towards_eps(eps, L):
    """Figure 3: after the switch k = L|s|/(eps - |s|); it diverges as |s| -> eps and the
    discrete guard evaluates it at most at |s| = (1 - 1e-3) eps (k <= 999 L)."""
    ctl = compiled("bfasmc_nn")
    p = ctl.params(eps=eps, L=L)
    qr, zero = np.array([0.3, -0.2]), np.zeros(N)

    def gain(s):     # e' = 0, so s = e
        state = ctl.with_field(ctl.reset(p, qr, zero), "phase", [1, 1])
        _, state = ctl.step(state, p, qr + s, zero, qr, zero, zero, 0.0)
        return ctl.field(state, "k")

    assert gain(np.full(N, eps / 2)) == pytest.approx([L, L], rel=1e-12)   # the jump at t_bar
    previous = 0.0
    for m in (1, 2, 3):
        a = eps * (1 - 10.0 ** -m)
        for sign in (1, -1):
            k = gain(np.full(N, sign * a))
            assert k == pytest.approx([L * a / (eps - a)] * N, rel=1e-9)
        assert k[0] > 10 * previous * 0.9 and k[0] >= L * (10 ** m - 1) * (1 - 1e-9)
        previous = k[0]
    for a in (eps * (1 - 1e-4), eps * (1 - 1e-6), eps, 2 * eps):
        assert gain(np.full(N, a)) == pytest.approx([999 * L] * N, rel=1e-9)


def test_bfasmc_adaptive_gain_bounded_and_frozen_after_the_switch():
    """Theorem 1: k_hat bounded in the reaching phase; it only grows before t_bar, never after."""
    run = case_a_run("bfasmc_nn")
    k_hat, t_bar = run["k_hat"], run["t_bar"][-1]
    assert np.all(run["phase"][-1] == 1) and np.all(t_bar > 0), "both joints reach the barrier phase"
    assert np.all(np.isfinite(k_hat)) and k_hat.max() < 10.0, k_hat.max(0)
    assert np.all(np.diff(k_hat, axis=0) >= 0)
    for i in range(N):
        after = run["t"] >= t_bar[i]
        assert np.all(k_hat[after, i] == k_hat[-1, i]), f"joint {i}: k_hat moved after t_bar"
    assert np.all(run["t_bar"][run["t"] < t_bar.min()] == -1)


def test_bfasmc_learning_after_the_switch_avoids_the_wind_up():
    """Option learn_after_switch = 1: no learning in the reaching transient, so no Gamma_hat
    wind-up: after the transient the barrier holds |s| < eps on every sample without
    touching the torque limits.  (With the default, learning in both phases, it does not:
    see the module docstring.)"""
    run = simulate(compiled("bfasmc_nn"), 3.0, noise=NOISE, record=("s", "violations"),
                   learn_after_switch=1)
    late = run["t"] >= 1.0
    eps = 0.005
    assert np.abs(run["s"][late]).max() < eps, describe(run)
    assert np.all(run["violations"][late] == run["violations"][-1])
    assert np.all(np.abs(run["tau"][late]) < np.array(LIMITS)), describe(run)
    assert np.all(steady_rmse(run) < eps), describe(run)


def lumped_disturbance(run, delta_m=1.0 / 60.0):
    """Gamma seen by the law, DeltaM q'' + Gamma = tau (eq. (20)), from the plant's
    mean acceleration over each sample."""
    return run["tau"] - delta_m * np.diff(run["dq"], axis=0) / DT


def test_nn_estimate_follows_an_injected_disturbance():
    """Holding q_d, a step torque d on the plant at t = 0.8 s shifts the lumped disturbance
    by -d (Gamma contains -tau_d).  Gamma_hat must follow Gamma before and after the step and
    move by about -d.  With the update's sign flipped, Gamma_hat runs away from Gamma (to
    about -1 and -2 N m) and this test fails."""
    d, t_on, qd = np.array([0.3, -0.2]), 0.8, np.array([0.5, 0.3])
    run = simulate(compiled("bfasmc_nn"), 1.6, reference=hold(qd), q0=qd,
                   disturbance=lambda t: d if t >= t_on else np.zeros(N), record=("gamma_hat",))
    gamma, gamma_hat, t = lumped_disturbance(run), run["gamma_hat"], run["t"]

    def mean(x, a, b):
        return x[(t >= a) & (t < b)].mean(axis=0)

    before, after = (t_on - 0.05, t_on), (t[-1] - 0.05, t[-1] + 1)
    for window in (before, after):
        assert np.abs(mean(gamma_hat, *window) - mean(gamma, *window)).max() < 0.05, \
            (window, mean(gamma_hat, *window), mean(gamma, *window))
    moved = mean(gamma_hat, *after) - mean(gamma_hat, *before)
    assert np.all(np.sign(moved) == -np.sign(d)) and np.abs(moved + d).max() < 0.06, (moved, -d)


# ---- Case A, every law -------------------------------------------------------------------

@pytest.mark.parametrize("name", LAW_NAMES)
def test_case_a_torque_within_limits_and_no_fault(name):
    run = case_a_run(name) if name != "computed_torque" else case_a_run(name, 0.0)
    assert np.all(np.isfinite(run["tau"])) and np.all(np.isfinite(run["state"]))
    assert np.all(np.abs(run["tau"]) <= np.array(LIMITS)), describe(run)
    assert compiled(name).field(run["state"], "faults") == 0


# RMSE bound after 1 s [rad], observed values in the comment
TRACKING = {
    ("bfasmc_nn", NOISE): 2 * 0.005,        # about 4.8e-3 = 0.97 eps on both joints
    ("fntsmc_leso", NOISE): 2e-4,           # about 5.5e-5
    ("computed_torque", 0.0): 1e-4,         # about 7e-6, 1.0e-5 (noise-free)
    ("computed_torque", NOISE): 1e-2,       # about 2.0e-3, 2.7e-3: torque noise through M^-1
}


@pytest.mark.parametrize("name, noise", list(TRACKING), ids=[f"{n}-noise{s}" for n, s in TRACKING])
def test_case_a_tracking(name, noise):
    run = case_a_run(name, noise)
    assert np.all(steady_rmse(run) < TRACKING[name, noise]), describe(run)


def test_ladrc_paper_gains_on_this_arm():
    """(wo, wc, b0) = (300, 1000, 60) is stable for b/b0 in about [0.22, 4.8]; this arm's
    decentralised input gain diag(M^-1) reaches about 30 b0.  Observed: the torque is on its
    limits on about 99.9 % of the samples and the steady RMSE is about (0.33, 0.07) rad.
    Only the robust part is asserted: finite, limited, no fault (the other test)."""
    q2 = np.linspace(-2.6, 2.6, 53)
    worst = max(np.diag(np.linalg.inv(REFERENCE.mass_matrix([0.0, x]))).max() for x in q2)
    assert worst > 4.8 * 60, worst
    run = case_a_run("ladrc")
    assert np.all(np.isfinite(run["e"])) and np.abs(run["e"]).max() < 2 * math.pi, describe(run)


@pytest.mark.parametrize("name", ["ladrc", "fntsmc_leso"])
def test_leso_recovers_a_known_total_disturbance(name):
    """On q'' = b0 tau + f with a constant f the ESO model is exact: z3 -> f whatever the
    control does, also from Case A's start, where the torque saturates at first.  From a
    start on the reference the law then tracks tightly."""
    f = np.array([5.0, -3.0])
    plant = double_integrator([60.0, 60.0], f)
    for q0 in (CASE_A_Q0, case_a(0.0)[0]):
        run = simulate(compiled(name), 0.5, q0=q0, plant=plant, record=("f_hat",))
        late = run["t"] >= 0.3
        assert np.abs(run["f_hat"][late] - f).max() < 1e-6 * np.abs(f).max(), q0
    assert np.all(steady_rmse(run, 0.3) < 1e-5), describe(run, 0.3)


# ---- non-finite measurements --------------------------------------------------------------

BAD_INPUTS = {"q0_nan": (0, math.nan), "dq1_nan": (N + 1, math.nan), "qr0_nan": (2 * N, math.nan),
              "t_nan": (5 * N, math.nan), "q1_inf": (1, math.inf), "dq0_-inf": (N, -math.inf)}


@pytest.mark.parametrize("module", ["math", "numpy"])
@pytest.mark.parametrize("name", LAW_NAMES)
def test_non_finite_input_holds_torque_and_state(name, module):
    ctl = compiled(name, module)
    p = ctl.params()
    q, dq = CASE_A_Q0.copy(), np.zeros(N)
    state = ctl.reset(p, q, dq)
    # numpy.select evaluates every branch: BFASMC-NN's unselected barrier branch divides by
    # zero before its switch, which is no error of the law
    with np.errstate(divide="ignore"):
        for k in range(20):
            tau, state = ctl.step(state, p, q, dq, *case_a(k * DT), k * DT)
            q, dq = arm_step(q, dq, tau, DT)
    good = [*q, *dq, *np.concatenate(case_a(20 * DT)), 20 * DT]
    for label, (where, value) in BAD_INPUTS.items():
        if module == "math" and math.isinf(value):
            continue      # math.sin(inf) raises ValueError: inf is tried through numpy
        bad = list(good)
        bad[where] = value
        with np.errstate(all="ignore"):
            tau, after = ctl.step(state, p, bad[:N], bad[N:2 * N], bad[2 * N:3 * N],
                                  bad[3 * N:4 * N], bad[4 * N:5 * N], bad[5 * N])
        assert np.array_equal(tau, ctl.field(state, "tau_prev")), label
        assert ctl.field(after, "faults") == ctl.field(state, "faults") + 1, label
        unchanged = ctl.with_field(after, "faults", ctl.field(state, "faults"))
        assert np.array_equal(unchanged, state), label
    with np.errstate(divide="ignore"):
        tau, after = ctl.step(state, p, good[:N], good[N:2 * N], good[2 * N:3 * N], good[3 * N:4 * N],
                              good[4 * N:5 * N], good[5 * N])
    assert np.all(np.isfinite(tau)) and np.all(np.isfinite(after))


@pytest.mark.parametrize("name", LAW_NAMES)
def test_numpy_and_math_printing_agree(name):
    fast, vector = compiled(name, "math"), compiled(name, "numpy")
    rng = np.random.default_rng(3)
    p = fast.params(psi_mode=1) if name == "bfasmc_nn" else fast.params()
    for _ in range(5):
        q, dq = rng.uniform(-1, 1, N), rng.uniform(-1, 1, N)
        state = fast.reset(p, q, dq)
        for _ in range(3):
            inputs = (q + rng.normal(0, 0.02, N), dq + rng.normal(0, 0.2, N), q, dq,
                      rng.uniform(-5, 5, N), rng.uniform(0, 2))
            tau_a, next_a = fast.step(state, p, *inputs)
            tau_b, next_b = vector.step(state, p, *inputs)
            np.testing.assert_allclose(tau_a, tau_b, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(next_a, next_b, rtol=1e-12, atol=1e-12)
            state = next_a


def test_held_fields_are_carried_by_the_wrapper_and_not_set_by_the_law():
    """A `held` state field (parts.held: computed at reset) has no update of its own: the
    wrapped law carries it unchanged, and a law that changes it is rejected."""
    sym, _, _, _, raw = derivation()
    law = next(law for law in raw if law.name == "ladrc")
    held = [f.name for f in law.state if f.held]
    assert held == ["eso_gains", "pd_gains"] and not set(held) & set(law.next_state)
    wrapped = wrap_law(law, sym, LIMITS, DT)
    for name in held:
        assert wrapped.next_state[name] == wrapped.state_of(name)
    changed = dataclasses.replace(law, next_state={**law.next_state, "pd_gains": [2 * x for x in law.state_of("pd_gains")]})
    with pytest.raises(LawError, match="changes the held field 'pd_gains'"):
        check(changed)
