"""BFASMC-NN's RBF layer as derive computes it (three exponentials and a geometric chain,
derive/control/bfasmc_nn.py) against the direct form it replaced (one exponential per centre),
and the step's weight update against the update written out with numpy.

* double: the chain agrees with exp(-|x - c_j 1|^2 / (2 b^2)) per centre to 1e-12 relative,
  element by element, over random layouts and states near and far from the centres (where
  the values underflow: each value the reference can represent as a normal double is
  matched; the others are below 1e-280 in both);
* float: the float32 evaluation stays within a first-order running error bound computed
  along the same expressions (RunningError of test_codegen_agreement, with a rule for the
  mirror select), and the bound is not vacuous;
* the step (lambdified, double): the next weights, Gamma_hat and the sliding variable match
  the numpy form of docs/controllers.md items 7-9 (direct basis, stepped weights, column
  norm limited to w_max) to 1e-12 relative, in both halves of the input space, with the
  projection active and not.
"""
from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from talon_robotics.derive.control.bfasmc_nn import declare, diagonal_gaussians, grid_ratios
from talon_robotics.derive.mechanics.graph import Graph
from test_codegen_agreement import SECOND_ORDER_MARGIN, U_FLOAT, RunningError
from test_laws import DT, N, compiled, graph_definitions

NODES = 20
INPUTS = 2 * N
SAMPLES = 400
TOLERANCE = 1e-12
NORMAL = 1e-290          # below this a double value may be subnormal after the chain's products


COMPARE = {sp.GreaterThan: np.greater_equal, sp.LessThan: np.less_equal,
           sp.StrictGreaterThan: np.greater, sp.StrictLessThan: np.less}


class LayerError(RunningError):
    """RunningError with the Piecewise that mirrors the chain: both branches are evaluated;
    the one selected by the double-precision condition carries its own bound, which is
    valid also at a tie, where both branches are the same node."""

    LIBM_ULPS = 4            # numpy's float32 exp: <= 4 ulp (glibc and newlib expf: <= 1)

    def __call__(self, expr, env):
        if isinstance(expr, sp.Piecewise):
            (value, condition), (other, _) = expr.args
            chosen = self._condition(condition, env)
            (v1, e1), (v2, e2) = self(value, env), self(other, env)
            return np.where(chosen, v1, v2), np.where(chosen, e1, e2)
        return super().__call__(expr, env)

    def _condition(self, condition, env):
        compare = COMPARE[type(condition)]
        return compare(self(condition.lhs, env)[0], self(condition.rhs, env)[0])


def layer():
    """The layer's expressions over symbols for x and the law's parameters, and the graph."""
    graph, law = Graph(), declare(N, NODES)
    x = list(sp.symbols(f"input0:{INPUTS}", real=True))
    # the held ratios as the reset computes them, so that their rounding is in the float bound
    basis = diagonal_gaussians(law, graph, x, NODES, grid_ratios(law, INPUTS, NODES))
    p = law.param
    params = [p("centre_min")[0], p("centre_max")[0], p("rbf_width")[0]]
    return graph, basis, x, params


def direct(x, low, high, b):
    """The old formulation: one exponential per centre, centres linspace(low, high, NODES)."""
    centres = np.linspace(low, high, NODES, axis=-1)              # (samples, NODES)
    squared = ((x[:, :, None] - centres[:, None, :]) ** 2).sum(axis=1)
    return np.exp(-squared / (2 * b[:, None] ** 2))


def random_layouts(rng, count):
    """Grids of random span and width, states near the centres and far from them."""
    low, high = rng.uniform(-2.0, -0.5, count), rng.uniform(0.5, 2.0, count)
    b = rng.uniform(0.5, 3.0, count)
    scale = np.where(rng.uniform(size=count) < 0.5, 2.0, 60.0)[:, None]
    x = rng.uniform(-1.0, 1.0, (count, INPUTS)) * scale
    x[: count // 8] = rng.uniform(-1.0, 1.0, (count // 8, 1)) * scale[: count // 8]   # on the diagonal
    return x, low, high, b


def as_float32(*arrays):
    return [np.asarray(a, dtype=np.float32).astype(float) for a in arrays]


@pytest.fixture(scope="module")
def lowered():
    graph, basis, x, params = layer()

    def evaluate(evaluator, x_values, param_values):
        env = {s.name: (v, 0.0) for s, v in zip(x + params, [*x_values.T, *param_values])}
        for symbol, expr in graph_definitions(graph, basis):
            env[symbol.name] = evaluator(expr, env)
        pairs = [evaluator(sp.sympify(e), env) for e in basis]
        return np.stack([v for v, _ in pairs], -1), np.stack([e for _, e in pairs], -1)

    single = sp.lambdify([x, params], basis, modules="numpy",
                         cse=lambda exprs: (graph_definitions(graph, exprs), exprs))
    return evaluate, single


def test_chain_matches_one_exponential_per_centre_in_double(lowered):
    evaluate, _ = lowered
    x, low, high, b = random_layouts(np.random.default_rng(13), SAMPLES)
    ours = evaluate(LayerError(), x, (low, high, b))[0]
    reference = direct(x, low, high, b)
    representable = reference >= NORMAL
    assert representable.mean() > 0.5 and (~representable).any(), "the states must reach both regimes"
    relative = np.abs(ours - reference)[representable] / reference[representable]
    assert relative.max() <= TOLERANCE, f"worst relative difference {relative.max():.3g}"
    assert np.all(np.isfinite(ours)) and np.all(ours[~representable] <= 1e-280)


def test_chain_neither_overflows_nor_loses_the_nearest_node_far_away(lowered):
    """A glitch of 1e3 to 1e6 on every input: every value is exactly 0, as the exact ones
    round to, and no NaN (0 * inf) appears.  At +-30 on the diagonal the values are 1e-183 to
    1e-196 and still match the direct form, the node nearest x the largest."""
    evaluate, _ = lowered
    count = 40
    sign = np.resize([1.0, -1.0], count)
    x = np.outer(np.geomspace(1e3, 1e6, count) * sign, np.ones(INPUTS))
    layout = (-np.ones(count), np.ones(count), 2.0 * np.ones(count))
    np.testing.assert_array_equal(evaluate(LayerError(), x, layout)[0], 0.0)
    x = np.outer(30.0 * sign, np.ones(INPUTS))
    chain, reference = evaluate(LayerError(), x, layout)[0], direct(x, *layout)
    assert np.max(np.abs(chain - reference) / reference) <= TOLERANCE
    np.testing.assert_array_equal(np.argmax(chain, axis=1), np.where(sign > 0, NODES - 1, 0))


def test_float_chain_within_its_running_error_bound(lowered):
    """float32 (numpy) against double: |difference| <= the first-order bound along the same
    expressions.  The chain's node k carries k ratio and k(k-1)/2 step roundings; the
    worst bound and error relative to the node are printed beside the direct form's."""
    evaluate, single = lowered
    x, low, high, b = random_layouts(np.random.default_rng(5), SAMPLES)
    x, low, high, b = as_float32(x, low, high, b)
    exact, bound = evaluate(LayerError(U_FLOAT), x, (low, high, b))
    exact_double = evaluate(LayerError(), x, (low, high, b))[0]
    np.testing.assert_array_equal(exact, exact_double)
    f32 = np.float32
    computed = np.stack(single([x.T[k].astype(f32) for k in range(INPUTS)],
                               [low.astype(f32), high.astype(f32), b.astype(f32)]), -1)
    assert computed.dtype == np.float32, "the float evaluation must stay in float32"
    difference = np.abs(computed.astype(float) - exact)
    subnormal = exact < 1e-30                # float32 loses relative precision below 1.2e-38
    ratio = difference[~subnormal] / (SECOND_ORDER_MARGIN * bound[~subnormal])
    worst_relative = np.max(difference[~subnormal] / exact[~subnormal])
    print(f"\nfloat chain: worst |float - double| / bound {ratio.max():.2f}, worst relative "
          f"{worst_relative:.2e} ({worst_relative / U_FLOAT:.0f} u), worst relative bound "
          f"{np.max(bound[~subnormal] / exact[~subnormal]) / U_FLOAT:.0f} u")
    assert ratio.max() <= 1.0, f"error exceeds the bound {ratio.max():.3g} times"
    assert ratio.max() > 1e-3, "the bound is vacuous"
    assert np.all(difference[subnormal] <= 1e-30)


# ---- the step's weight update against the numpy form --------------------------------------

def numpy_update(ctl, p, state, q, dq, qr, dqr):
    """docs/controllers.md items 7-9 written out: s, the direct basis, Gamma_hat = W^T Phi,
    W + dt (-eta Phi s^T - eta sigma_w W), each column's norm limited to w_max."""
    def get(name):
        return np.asarray(p[param_slice(ctl, name)])
    lam, gam, scale = get("lam"), get("gam"), get("x_scale")
    low, high, b = get("centre_min")[0], get("centre_max")[0], get("rbf_width")[0]
    eta, sigma_w, w_max = get("eta")[0], get("sigma_w")[0], get("w_max")[0]
    e, de = q - qr, dq - dqr
    s = e + lam * np.abs(de) ** gam * np.tanh(de)
    x = np.concatenate([e, de]) / scale
    phi = direct(x[None], np.array([low]), np.array([high]), np.array([b]))[0]
    W = ctl.field(state, "W")
    stepped = W + DT * (-eta * np.outer(phi, s) - eta * sigma_w * W)
    norms = np.linalg.norm(stepped, axis=0)
    return s, W.T @ phi, stepped * (w_max / np.maximum(norms, w_max))


def param_slice(ctl, name):
    start = 0
    for f in ctl.law.params:
        if f.name == name:
            return slice(start, start + f.size)
        start += f.size
    raise KeyError(name)


@pytest.mark.parametrize("w_scale, sigma_w", [(0.1, 0.0), (3.0, 0.0), (3.0, 0.5)],
                         ids=["inside the bound", "projected", "projected, sigma-modified"])
def test_step_weight_update_matches_the_numpy_form(w_scale, sigma_w):
    ctl = compiled("bfasmc_nn")
    rng = np.random.default_rng(29)
    p = ctl.params(sigma_w=sigma_w)
    projected = 0
    for k in range(12):
        q, dq = rng.uniform(-1, 1, N), rng.uniform(-2, 2, N)
        qr, dqr = q + rng.uniform(-1, 1, N) * (0.05 if k % 2 else 2.0), dq + rng.uniform(-3, 3, N)
        state = ctl.reset(p, q, dq)
        state = ctl.with_field(state, "W", rng.standard_normal((NODES, N)) * w_scale)
        _, after = ctl.step(state, p, q, dq, qr, dqr, np.zeros(N), 0.0)
        s, gamma_hat, W = numpy_update(ctl, p, state, q, dq, qr, dqr)
        for name, expected in (("s", s), ("gamma_hat", gamma_hat), ("W", W)):
            got = ctl.field(after, name)
            assert np.max(np.abs(got - expected)) <= TOLERANCE * np.max(np.abs(expected)), (k, name)
        projected += bool(np.any(np.linalg.norm(W, axis=0) >= p[param_slice(ctl, "w_max")][0] * (1 - 1e-12)))
    assert (projected > 0) == (w_scale > 1.0), projected
