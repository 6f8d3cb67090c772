"""Every generated function agrees with the derivation it came from, in every language.

For the paper arm, a 6-joint (UR5) and a 7-joint (Panda) robot, each generated function is
evaluated at SAMPLES random inputs in four ways:

(a) source: the spec's output expressions evaluated through the derivation graph itself,
    i.e. before the one CSE, the renaming and the printers.  Substituting the graph into one
    expression would blow up for 6 and 7 joints, so ``graph.definitions`` are evaluated one
    after another (insertion order respects dependencies), in numpy over the whole batch;
(b) the generated Python module, batched;
(c) the generated C in double, through ctypes;
(d) the CasADi functions loaded from ``<name>_model.casadi``.

(b), (c) and (d) must match (a) to 1e-12 relative (norm-wise, per sample).  The float C build
must stay within a first-order running error bound computed along the lowered Program (see
:class:`RunningError`).  The inverse kinematics of the paper arm is checked by what it means:
its solutions reach the target; out of reach it returns reach < 0 and the nearest pose.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pytest
import sympy as sp
from support.harness import ROOT, relative_error
from talon_robotics.derive.codegen import casadi as casadi_model
from talon_robotics.derive.input.robot import DEFAULT_ROBOT, Robot
from talon_robotics.derive.mechanics.chain import chain_from_robot
from talon_robotics.derive.mechanics.graph import Graph
from talon_robotics.derive.mechanics.model import model_specs

PAPER_ARM = DEFAULT_ROBOT
ROBOTS = [PAPER_ARM, ROOT / "tests" / "robots" / "ur5.yaml", ROOT / "tests" / "robots" / "panda.yaml"]
SAMPLES = 200
TOLERANCE = 1e-12
U_FLOAT = 2.0 ** -24          # unit roundoff of IEEE single precision (round to nearest)
SECOND_ORDER_MARGIN = 1.01    # room for the O(u^2) terms RunningError drops


# ---- a numeric evaluator that also bounds rounding errors ----------------------------------

class RunningError:
    """Value and first-order bound on the rounding error of a sympy expression evaluated in
    floating point with unit roundoff ``u`` (running error analysis: Wilkinson; Higham,
    *Accuracy and Stability of Numerical Algorithms*, 2nd ed., sections 3.1-3.3).

    Each value ``v`` carries ``e`` >= |computed - exact|.  With u = 0 it is a plain numpy
    evaluator (every e is 0).  The rules, for the operations the C printer emits:

    * a constant or input: e = u|v| unless it is exactly representable (the literal ``xF``
      and the float argument are rounded once);
    * an n-term sum: e = sum e_i + (n-1) u sum|v_i|; each of the n-1 additions rounds a
      partial sum no larger than sum|v_i|, whatever order the printer chose;
    * a product: e = sum_i e_i prod_{j!=i}|v_j| + (m-1) u|v|, m the factors other than -1
      (negation is exact); the printer's ``a/b`` rounds once where this counts 1/b and the
      product, so the bound only over-counts;
    * x^k: |k||x|^(k-1) e + (|k|-1 + [k<0]) u|v| (x*x*... and one division); sqrt: e/(2 sqrt x)
      + u|v| (IEEE sqrt is correctly rounded);
    * sin, cos, acos, atan2: |f'| e + LIBM_ULPS ulp of the result (1 ulp <= 2u|v|); for sin
      and cos |f'| is taken as |cos v| + e (resp. |sin v| + e), the largest slope on the
      interval;
    * exp: v e + LIBM_ULPS ulp of the result (|f'| = v); abs: exact, e unchanged;
    * sign(x): 0 if |x| > e (the sign cannot flip), else the jump, 2;
    * min, max: exact, and they move no more than their arguments: max e_i.

    Products of two error terms (order u^2) are dropped; relative to the bound they are of
    order (operations) * u < 1e-3 for these programs, which SECOND_ORDER_MARGIN covers.
    """

    # glibc lists at most 1-2 ulp for sinf, cosf, acosf, atan2f; the generated C's own sin, cos
    # and exp are within 2 (tests/test_elementary.py)
    LIBM_ULPS = 2

    def __init__(self, u: float = 0.0):
        self.u, self.libm = u, 2 * self.LIBM_ULPS * u

    def rounded(self, value: float) -> float:
        exact = self.u == 0 or float(np.float32(value)) == value
        return 0.0 if exact else self.u * abs(value)

    def __call__(self, expr, env: dict):
        if expr.is_Symbol:
            return env[expr.name]
        if expr.is_Number:
            return float(expr), self.rounded(float(expr))
        args = [self(a, env) for a in expr.args]
        values, errors = [a[0] for a in args], [a[1] for a in args]
        u = self.u
        if expr.is_Add:
            return sum(values), sum(errors) + (len(values) - 1) * u * sum(np.abs(v) for v in values)
        if expr.is_Mul:
            return self._product(expr, values, errors)
        if expr.is_Pow:
            return self._power(expr.exp, values[0], errors[0])
        x, e = values[0], errors[0]
        if isinstance(expr, sp.sin):
            v = np.sin(x)
            return v, e * (np.abs(np.cos(x)) + e) + self.libm * np.abs(v)
        if isinstance(expr, sp.cos):
            v = np.cos(x)
            return v, e * (np.abs(np.sin(x)) + e) + self.libm * np.abs(v)
        if isinstance(expr, sp.acos):
            v = np.arccos(x)
            return v, e / np.sqrt(1 - x * x) + self.libm * np.abs(v)
        if isinstance(expr, sp.atan2):
            (y, x), (ey, ex) = values, errors
            v = np.arctan2(y, x)
            return v, (np.abs(x) * ey + np.abs(y) * ex) / (x * x + y * y) + self.libm * np.abs(v)
        if isinstance(expr, sp.exp):
            v = np.exp(x)
            return v, v * e + self.libm * v
        if isinstance(expr, sp.Abs):
            return np.abs(x), e
        if isinstance(expr, sp.sign):
            return np.sign(x), np.where(np.abs(x) > e, 0.0, 2.0)
        if isinstance(expr, (sp.Min, sp.Max)):
            # C99 fmin/fmax (a NaN is ignored, like np.fmin); exact, and 1-Lipschitz
            pick = np.fmin if isinstance(expr, sp.Min) else np.fmax
            for y, ey in zip(values[1:], errors[1:]):
                x, e = pick(x, y), np.maximum(e, ey)
            return x, e
        raise TypeError(f"RunningError: no rule for {type(expr).__name__}")

    def _product(self, expr, values, errors):
        value, error = 1.0, 0.0
        for i, e in enumerate(errors):
            others = 1.0
            for j, v in enumerate(values):
                if j != i:
                    others = others * v
            value, error = value * values[i], error + e * np.abs(others)
        roundings = max(sum(1 for a in expr.args if a != -1) - 1, 0)
        return value, error + roundings * self.u * np.abs(value)

    def _power(self, exponent, x, e):
        if exponent == sp.Rational(1, 2):
            v = np.sqrt(x)
            return v, e / (2 * v) + self.u * v
        if not exponent.is_Integer:
            raise TypeError(f"RunningError: no rule for x**{exponent}")
        k = int(exponent)
        v = x ** float(k)
        roundings = abs(k) - 1 + (k < 0)
        return v, abs(k) * np.abs(x) ** float(k - 1) * e + roundings * self.u * np.abs(v)


def evaluate_flat(evaluator, expressions, env, count):
    """(values, bounds), each (count, len(expressions)), of expressions over a batch env."""
    pairs = [evaluator(sp.sympify(e), env) for e in expressions]
    values = np.stack([np.broadcast_to(v, (count,)) for v, _ in pairs], axis=-1)
    bounds = np.stack([np.broadcast_to(b, (count,)) for _, b in pairs], axis=-1)
    return values, bounds


# ---- random inputs -------------------------------------------------------------------------

def joint_ranges(robot: Robot):
    """Joint-angle limits, an infinite side replaced by +-pi."""
    lo = np.array([j.limits.q[0] for j in robot.joints])
    hi = np.array([j.limits.q[1] for j in robot.joints])
    return np.where(np.isfinite(lo), lo, -math.pi), np.where(np.isfinite(hi), hi, math.pi)


def reachable_targets(robot: Robot, rng, count):
    """Tip positions of a planar 2R arm with |q2| in [0.2, pi - 0.2]: reachable, and away from
    the stretched and folded configurations where acos has an infinite slope."""
    l1, l2 = robot.joints[0].a, robot.joints[1].a
    q1 = rng.uniform(-math.pi, math.pi, count)
    q2 = rng.choice([-1.0, 1.0], count) * rng.uniform(0.2, math.pi - 0.2, count)
    return np.stack([l1 * np.cos(q1) + l2 * np.cos(q1 + q2), l1 * np.sin(q1) + l2 * np.sin(q1 + q2)], -1)


def sample_inputs(robot: Robot, inputs, rng, count) -> dict[str, np.ndarray]:
    """A (count, size) array for every input name: states within the robot's limits (speeds
    and torques capped so that no term dwarfs the others); unknown inputs in [-1, 1]."""
    n = robot.dof
    lo, hi = joint_ranges(robot)
    dq_max = np.array([min(2.0, j.limits.dq) for j in robot.joints])
    tau_max = np.array([min(10.0, j.limits.torque) for j in robot.joints])
    known = {
        "q": lambda: rng.uniform(lo, hi, (count, n)),
        "dq": lambda: rng.uniform(-1, 1, (count, n)) * dq_max,
        "ddq": lambda: rng.uniform(-2, 2, (count, n)),
        "tau": lambda: rng.uniform(-1, 1, (count, n)) * tau_max,
        "target": lambda: reachable_targets(robot, rng, count),
    }
    samples = {}
    for arg in inputs:
        if arg.name not in samples:
            make = known.get(arg.name, lambda: rng.uniform(-1, 1, (count, arg.size)))
            samples[arg.name] = make()
            assert samples[arg.name].shape == (count, arg.size), arg.name
    return samples


# ---- the four evaluations of one robot -----------------------------------------------------

@dataclass
class FunctionRun:
    """One function at SAMPLES inputs: every output flattened and concatenated per sample."""
    inputs: list
    source: np.ndarray
    python: np.ndarray
    c_double: np.ndarray
    casadi: np.ndarray
    c_float: np.ndarray
    float_bound: np.ndarray


@dataclass
class RobotRun:
    generated: object
    functions: dict = field(default_factory=dict)


def per_sample(call, inputs) -> np.ndarray:
    """Call a one-sample function at every row of the inputs; (count, total output size).
    A function without inputs (base_parameters) is called SAMPLES times alike."""
    rows = []
    for k in range(len(inputs[0]) if inputs else SAMPLES):
        out = call(*[x[k] for x in inputs])
        out = list(out.values()) if isinstance(out, dict) else out    # CasADi, called without inputs
        out = out if isinstance(out, (list, tuple)) else [out]
        rows.append(np.concatenate([np.ravel(np.asarray(o, dtype=float)) for o in out]))
    return np.array(rows)


def source_graph(robot: Robot):
    """The derivation graph and the specs over it, derived afresh (run() does not expose it)."""
    graph = Graph()
    specs = {s.name: s for s in model_specs(chain_from_robot(robot), graph)}
    return graph, specs


def evaluate_source(graph, inputs_by_symbol):
    """Every graph definition, in insertion order (dependencies first), over the batch."""
    plain, env = RunningError(), dict(inputs_by_symbol)
    for symbol, expr in graph.definitions.items():
        env[symbol.name] = plain(expr, env)
    return env


def float_bound(program, inputs, count):
    """Running error bound of the float build along the lowered Program, inputs rounded."""
    evaluator, env = RunningError(U_FLOAT), {}
    for arg, x in zip(program.spec.inputs, inputs):
        for k, symbol in enumerate(arg.symbols):
            env[symbol.name] = (x[:, k], U_FLOAT * np.abs(x[:, k]))
    for symbol, expr in program.temporaries:
        env[symbol.name] = evaluator(expr, env)
    flat = [e for out in program.outputs for e in out]
    return evaluate_flat(evaluator, flat, env, count)[1]


@pytest.fixture(scope="module", params=ROBOTS, ids=[p.stem for p in ROBOTS])
def robot_run(request, generated_robots, c_models) -> RobotRun:
    generated = generated_robots(request.param)
    robot, programs = generated.robot, {p.spec.name: p for p in generated.result.programs}
    graph, specs = source_graph(robot)
    assert specs.keys() == programs.keys(), "a fresh derivation must give the same functions"
    rng = np.random.default_rng(2024)
    samples = sample_inputs(robot, [a for s in specs.values() for a in s.inputs], rng, SAMPLES)
    env = {s.name: (samples[a.name][:, k], 0.0)
           for spec in specs.values() for a in spec.inputs for k, s in enumerate(a.symbols)}
    env = evaluate_source(graph, env)
    python, casadi = generated.python(), casadi_model.load(generated.path(".casadi"))
    c_double, c_float = c_models(request.param), c_models(request.param, single=True)
    run = RobotRun(generated)
    for name, spec in specs.items():
        inputs = [samples[a.name] for a in spec.inputs]
        flat_source = [e for out in spec.outputs for e in out.expressions]
        run.functions[name] = FunctionRun(
            inputs=inputs,
            source=evaluate_flat(RunningError(), flat_source, env, SAMPLES)[0],
            python=per_sample(getattr(python, name), inputs),
            c_double=per_sample(getattr(c_double, name), inputs),
            casadi=per_sample(casadi[name], inputs),
            c_float=per_sample(getattr(c_float, name), inputs),
            float_bound=float_bound(programs[name], inputs, SAMPLES))
    return run


def worst_relative_error(actual, expected) -> float:
    return max(relative_error(a, e) for a, e in zip(actual, expected))


# ---- tests ---------------------------------------------------------------------------------

def test_python_c_and_casadi_match_the_derivation(robot_run):
    """Each backend against the un-lowered graph: catches CSE, renaming, printing, literal
    and layout (row-major / CasADi column-major) mistakes."""
    failures = []
    for name, f in robot_run.functions.items():
        assert np.all(np.isfinite(f.source)), f"{name}: the source is not finite at the samples"
        for backend in ("python", "c_double", "casadi"):
            error = worst_relative_error(getattr(f, backend), f.source)
            if not error <= TOLERANCE:
                failures.append(f"{name} ({backend}): relative error {error:.3g}")
    assert not failures, "\n".join(failures)


def test_float_build_within_running_error_bound(robot_run):
    """|C float - C double| <= the first-order error bound of the float evaluation (RunningError
    along the lowered Program, which is what the C prints).  A silent promotion would only
    lower the error; what fails this is lost precision: a truncated literal, a wrong-precision
    libm call, an expression printed differently from the Program."""
    ratios, failures = {}, []
    for name, f in robot_run.functions.items():
        bound = SECOND_ORDER_MARGIN * f.float_bound
        difference = np.abs(f.c_float - f.c_double)
        exact = bound == 0
        if np.any(difference[exact] != 0):
            failures.append(f"{name}: entries with a zero bound differ")
        ratios[name] = float(np.max(difference[~exact] / bound[~exact], initial=0.0))
        if ratios[name] > 1:
            failures.append(f"{name}: error exceeds the bound {ratios[name]:.3g} times")
    print(f"\n{robot_run.generated.name}: worst |float - double| / bound: "
          + ", ".join(f"{n} {r:.2f}" for n, r in ratios.items()))
    assert not failures, "\n".join(failures)


def test_float_bound_is_not_vacuous(robot_run):
    """The bound must mean something: for every function the observed error reaches at least
    1/1000 of it.  A float build that secretly computed in double (ratio ~1e-9) or a bound
    grown loose by a wrong rule fails here."""
    for name, f in robot_run.functions.items():
        difference, bound = np.abs(f.c_float - f.c_double), f.float_bound
        ratio = np.max(difference[bound > 0] / bound[bound > 0])
        assert ratio > 1e-3, f"{name}: observed error only {ratio:.2g} of the bound"


def test_casadi_derivative_functions(robot_run):
    """The derivatives exist only in CasADi, so they are checked by identities: d tau/d ddq
    is M(q), d ddq/d tau is M(q)^-1, and the linearisation's A matches central differences
    of the generated Python's forward dynamics (error O(h^2) + O(eps/h) ~ 1e-9)."""
    generated = robot_run.generated
    casadi, python, n = casadi_model.load(generated.path(".casadi")), generated.python(), generated.robot.dof
    q, dq, ddq = robot_run.functions["inverse_dynamics"].inputs
    tau = robot_run.functions["forward_dynamics"].inputs[2]
    masses = robot_run.functions["mass_matrix"].source.reshape(-1, n, n)
    h, steps = 1e-6, np.vstack([np.eye(2 * n), -np.eye(2 * n)]) * 1e-6
    for k in range(10):
        M = masses[k]
        assert relative_error(casadi["inverse_dynamics_jacobians"](q[k], dq[k], ddq[k])[2], M) <= TOLERANCE
        d_ddq_d_tau = np.array(casadi["forward_dynamics_jacobians"](q[k], dq[k], tau[k])[2])
        assert relative_error(d_ddq_d_tau @ M, np.eye(n)) <= 1e-10
        A, B = (np.array(m) for m in casadi["linearization"](q[k], dq[k], tau[k]))
        x = np.concatenate([q[k], dq[k]]) + steps
        xdot = np.hstack([x[:, n:], python.forward_dynamics(x[:, :n], x[:, n:], tau[k])])
        finite_differences = (xdot[:2 * n] - xdot[2 * n:]).T / (2 * h)
        assert relative_error(A, finite_differences) <= 1e-6
        assert relative_error(B, np.vstack([np.zeros((n, n)), d_ddq_d_tau])) <= TOLERANCE


@pytest.fixture(scope="module")
def paper_arm(generated_robots, c_models):
    generated = generated_robots(PAPER_ARM)
    return generated, generated.python(), c_models(PAPER_ARM)


def test_inverse_kinematics_reaches_the_target(paper_arm):
    generated, python, _ = paper_arm
    targets = reachable_targets(generated.robot, np.random.default_rng(7), SAMPLES)
    out = python.inverse_kinematics(targets)
    assert np.all(out[:, 4] >= 0), "reachable targets must have reach >= 0"
    assert np.all(out[:, 1] >= 0) and np.all(out[:, 3] <= 0), "elbow up is q2 >= 0"
    reach = generated.robot.joints[0].a + generated.robot.joints[1].a
    for q in (out[:, 0:2], out[:, 2:4]):
        tip = python.end_effector_pose(q)[:, :2, 3]
        assert np.max(np.abs(tip - targets)) <= TOLERANCE * reach


def test_unreachable_target_gives_negative_reach(paper_arm):
    """Out of reach, reach < 0 and (cos q2 clipped to [-1, 1]) both solutions are the nearest
    stretched or folded pose: the tip on the target's ray, on the nearest annulus circle.
    Python, C and CasADi must say the same."""
    generated, python, c = paper_arm
    l1, l2 = generated.robot.joints[0].a, generated.robot.joints[1].a
    casadi = casadi_model.load(generated.path(".casadi"))["inverse_kinematics"]
    # beyond the outer circle (two directions), inside the inner one (two directions)
    targets = np.array([[1.01 * (l1 + l2), 0.0], [-1.0, -2.0], [0.5 * abs(l1 - l2), 0.0],
                        [-0.02, 0.05]])
    radius = np.hypot(*targets.T)
    nearest = np.where(radius > l1 + l2, l1 + l2, abs(l1 - l2))[:, None] * targets / radius[:, None]
    outputs = {"python": python.inverse_kinematics(targets),
               "c": np.array([c.inverse_kinematics(t) for t in targets]),
               "casadi": per_sample(casadi, [targets])}
    for backend, out in outputs.items():
        assert np.all(out[:, 4] < 0), backend
        assert relative_error(out, outputs["python"]) <= TOLERANCE, backend
        for q in (out[:, 0:2], out[:, 2:4]):
            tip = python.end_effector_pose(q)[:, :2, 3]
            assert np.max(np.abs(tip - nearest)) <= TOLERANCE * (l1 + l2), backend


def test_linearisation_about_the_hanging_rest_pose_has_the_expected_eigenvalues(generated_robots):
    """The paper arm hangs at q = (-pi/2, 0) (gravity along -y) with tau = 0.  Linearised,
    M ddx + D dx + K x = 0 with M from eq. (10) at q2 = 0, D = diag(Fv) (the Coulomb term's
    derivative is 0, as CasADi's sign' = 0), and
    K = dG/dq = g [[a + b, b], [b, b]], a = m1 c1 + (m2 + me) l1, b = m2 c2 + me l2, written
    here from the paper's parameters.  The eigenvalues of CasADi's A must be the roots of
    det(lambda^2 M + lambda D + K) = 0: two lightly damped pendulum modes."""
    generated = generated_robots(DEFAULT_ROBOT)
    functions = casadi_model.load(generated.path(".casadi"))
    m1, m2, me, l1, l2, c1, c2, I1, I2, g, fv = 0.089, 0.227, 0.03, 0.113, 0.4, 0.05, 0.2, 9.5e-5, 3.0e-3, 9.8, 0.002
    M = np.array([[I1 + m1 * c1**2 + I2 + m2 * (l1**2 + c2**2 + 2 * l1 * c2) + me * (l1 + l2)**2,
                   I2 + m2 * (c2**2 + l1 * c2) + me * (l2**2 + l1 * l2)],
                  [0.0, I2 + m2 * c2**2 + me * l2**2]])
    M[1, 0] = M[0, 1]
    a, b = m1 * c1 + (m2 + me) * l1, m2 * c2 + me * l2
    K = g * np.array([[a + b, b], [b, b]])
    D = fv * np.eye(2)
    # companion form of the quadratic eigenproblem
    expected = np.linalg.eigvals(np.block([[np.zeros((2, 2)), np.eye(2)],
                                           [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]]))
    A, _ = functions["linearization"]([-np.pi / 2, 0.0], [0.0, 0.0], [0.0, 0.0])
    actual = np.linalg.eigvals(np.array(A))
    key = lambda z: (round(z.imag, 6), round(z.real, 6))  # noqa: E731
    np.testing.assert_allclose(sorted(actual, key=key), sorted(expected, key=key), rtol=1e-9)
    assert np.all(actual.real < 0) and np.all(np.abs(actual.imag) > 1.0)    # damped oscillations
