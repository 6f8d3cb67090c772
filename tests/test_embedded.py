"""The controller as it runs on a microcontroller (docs/embedded.md): the study section, the
quantised encoder, the torque resolution and the delay against hand-made sequences, and the
float controller beside the double plant in one C program."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
import sympy as sp
from support.harness import CModule
from talon_robotics.derive.input.robot import DEFAULT_ROBOT
from talon_robotics.runtime import api, closed_loop_c
from talon_robotics.runtime.embedded.settings import Embedded
from talon_robotics.runtime.models import python_control
from talon_robotics.runtime.plan import resolve
from talon_robotics.runtime.simulate import Settings, simulate
from talon_robotics.runtime.study import StudyFileError
from test_codegen_agreement import U_FLOAT, RunningError

pytestmark = pytest.mark.skipif(not closed_loop_c.available(), reason="no C compiler")

SECOND_ORDER_MARGIN = 1.01    # as tests/test_codegen_agreement.py: room for the dropped O(u^2) terms
UNSATURATED = {"q": [0.0, 1.0], "dq": [math.pi, 0.0]}   # on Case A's reference: torques below the limit


def case_a(duration: float, **study_changes):
    """Case A's plan (Table 2 gains), shortened, without torque noise unless asked."""
    study = api.change(api.load_study("case-a"), duration=duration, gains=("paper",), **study_changes)
    return resolve(study)


def run(plan, law: str, embedded: Embedded | None, scenario=None):
    scenario = replace(scenario or plan.scenarios[0], embedded=embedded)
    settings = Settings(dt=plan.study.dt, backend="c", gains="paper")
    return simulate(scenario, law, settings, params=dict(plan.params["paper"][law]))


# ---- the study section ------------------------------------------------------------------------

@pytest.mark.parametrize("section, field, words", [
    ({"precision": "half"}, "embedded.precision", "expected one of double, float"),
    ({"encoder_counts": 1}, "embedded.encoder_counts", ">= 2"),
    ({"delay": -1}, "embedded.delay", ">= 0"),
    ({"torque_resolution": 0}, "embedded.torque_resolution", "> 0"),
    ({"mcu": {"core": "cortex-m7"}}, "embedded.mcu.core", "cortex-m4"),
    ({"velocity_filter_hz": 100.0}, "embedded.velocity_filter_hz", "set encoder_counts too"),
    ({"encoder_bits": 14}, "embedded.encoder_bits", "unknown field"),
])
def test_a_bad_field_is_one_line_naming_it(section, field, words):
    data = {"name": "x", "robot": "paper_arm", "duration": 1.0, "dt": 1e-4,
            "reference": {"type": "sinusoid", "amplitude": 1.0, "frequency": 0.5}, "embedded": section}
    with pytest.raises(StudyFileError) as error:
        api.parse_study(data, ".")
    assert error.value.field == field and words in error.value.message, str(error.value)


def test_the_section_parses_and_each_option_is_off_by_default():
    study = api.parse_study({"name": "x", "robot": "paper_arm", "duration": 1.0, "dt": 1e-4,
                             "reference": {"type": "sinusoid", "amplitude": 1.0, "frequency": 0.5},
                             "embedded": {"precision": "float", "encoder_counts": 16384, "delay": 1,
                                          "torque_resolution": 0.001,
                                          "mcu": {"core": "cortex-m4", "clock_hz": 168.0e6}}}, ".")
    assert study.embedded == Embedded("float", 16384, 1, 0.001)
    assert Embedded().loop_array(2, 1e-4) is None and not Embedded(precision="float").io_changed


def test_the_python_backend_refuses_embedded():
    plan = case_a(0.01)
    with pytest.raises(ValueError, match="c backend only"):
        simulate(replace(plan.scenarios[0], embedded=Embedded()), "pd_gravity", Settings(backend="python"))


# ---- quantisation and delay against hand-made sequences -----------------------------------------

def test_a_step_through_the_encoder():
    """16 counts per revolution (pi/8 rad): joint 1 starts 0.49 of a count above 0 and reads
    0, joint 2 0.51 and reads one count; along the run every reading is the nearest count of
    the true angle, and dq is the difference of successive readings over dt (0 at first)."""
    step = 2 * math.pi / 16
    plan = case_a(0.3)
    scenario = replace(plan.scenarios[0], q0=(0.49 * step, 0.51 * step))
    out = run(plan, "pd_gravity", Embedded(encoder_counts=16), scenario)
    q_read, dq_read = out.measured[:, :2], out.measured[:, 2:]
    assert q_read[0].tolist() == [0.0, step]
    assert np.array_equal(q_read, step * np.floor(out.q / step + 0.5))     # noise-free study: q exactly
    assert len(np.unique(q_read[:, 1])) >= 3, "the run must step through several counts"
    assert dq_read[0].tolist() == [0.0, 0.0]
    assert np.array_equal(dq_read[1:], (q_read[1:] - q_read[:-1]) / plan.study.dt)


def test_the_velocity_filter_is_a_first_order_low_pass_of_the_difference():
    plan = case_a(0.2)
    settings = Embedded(encoder_counts=4096, velocity_filter_hz=200.0)
    out = run(plan, "pd_gravity", settings)
    q_read, dq_read = out.measured[:, :2], out.measured[:, 2:]
    weight = 1 - math.exp(-2 * math.pi * 200.0 * plan.study.dt)
    expected = np.zeros_like(dq_read)
    for k in range(1, len(expected)):
        difference = (q_read[k] - q_read[k - 1]) / plan.study.dt
        expected[k] = expected[k - 1] + weight * (difference - expected[k - 1])
    np.testing.assert_allclose(dq_read, expected, rtol=0, atol=1e-12 * np.abs(expected).max())


@pytest.mark.parametrize("delay", [1, 3])
def test_a_delayed_and_rounded_torque(delay):
    """The torque computed at period k, rounded to the nearest 0.01 N m, is applied during
    period k + delay; the first `delay` periods apply zero torque."""
    plan = case_a(0.05, initial=UNSATURATED)
    out = run(plan, "computed_torque", Embedded(delay=delay, torque_resolution=0.01))
    rounded = 0.01 * np.floor(out.command / 0.01 + 0.5)
    assert np.all(out.tau[:delay] == 0.0)
    assert np.array_equal(out.tau[delay:], rounded[:-delay])
    assert np.any(rounded != out.command), "the rounding must change some torques"
    assert np.all(np.abs(out.tau[delay:] - out.command[:-delay]) <= 0.005 + 1e-15)


def test_without_io_options_the_double_loop_is_the_ideal_run_bit_for_bit():
    plan = case_a(0.2, disturbances={"torque_noise_std": 0.15})
    ideal, same = run(plan, "bfasmc_nn", None), run(plan, "bfasmc_nn", Embedded())
    assert np.array_equal(ideal.q, same.q) and np.array_equal(ideal.tau, same.tau)
    assert np.array_equal(same.command, same.tau) and np.array_equal(same.measured[:, :2], same.q)


# ---- float controller, double plant -----------------------------------------------------------

class ControlRunningError(RunningError):
    """RunningError with the control laws' extra nodes: a Piecewise takes the branch its
    conditions select on the double values (the float build takes the same branch unless a
    condition sits within rounding of its boundary: asserted by the caller's agreement), exp
    and powf as libm functions (LIBM_ULPS, like sin and cos), tanh with TANH_ULPS (the
    generated C's own tanh, e / (e + 2), is within 3 ulp: tests/test_elementary.py) and Abs as
    the exact function it is."""

    TANH_ULPS = 3

    def __call__(self, expr, env):
        if isinstance(expr, (sp.logic.boolalg.Boolean, sp.core.relational.Relational)) and not expr.is_Symbol:
            return self.truth(expr, env), 0.0          # a flag (the step's finiteness guard)
        if isinstance(expr, sp.Piecewise):
            values, errors, chosen = 0.0, 0.0, False
            for branch, condition in reversed(expr.args):
                take = self.truth(condition, env)
                v, e = self(branch, env)
                values, errors = np.where(take, v, values), np.where(take, e, errors)
                chosen = np.logical_or(chosen, take)
            assert np.all(chosen), "a Piecewise without a true branch"
            return values, errors
        if expr.is_Pow and not (expr.exp.is_Integer or expr.exp == sp.Rational(1, 2)):
            (x, ex), (y, ey) = self(expr.base, env), self(expr.exp, env)     # powf(x, y), x > 0
            v = np.power(x, y)
            through_x = np.where(ex == 0, 0.0, np.abs(y * np.power(x, y - 1)) * ex)   # an exact 0 stays exact
            # for 0 < y <= 1, |a^y - b^y| <= |a - b|^y: finite where the derivative is not (x = 0)
            through_x = np.where((y > 0) & (y <= 1), np.fmin(through_x, ex ** y), through_x)
            through_y = np.where((ey == 0) | (v == 0), 0.0, np.abs(v * np.log(x)) * ey)   # 0^y = 0 for y > 0
            return v, through_x + through_y + self.libm * np.abs(v)
        if isinstance(expr, sp.tanh):
            x, e = self(expr.args[0], env)
            v = np.tanh(x)
            return v, e * (1 - v * v) + 2 * self.TANH_ULPS * self.u * np.abs(v)
        if isinstance(expr, sp.exp):
            x, e = self(expr.args[0], env)
            v = np.exp(x)
            return v, e * v + self.libm * v
        if isinstance(expr, sp.Abs):
            x, e = self(expr.args[0], env)
            return np.abs(x), e
        return super().__call__(expr, env)

    def truth(self, condition, env):
        if condition is sp.true:
            return True
        if condition.is_Symbol:
            return env[condition.name][0]
        if isinstance(condition, sp.And):
            return np.logical_and.reduce([self.truth(c, env) for c in condition.args])
        if isinstance(condition, sp.Or):
            return np.logical_or.reduce([self.truth(c, env) for c in condition.args])
        if isinstance(condition, sp.Not):
            return np.logical_not(self.truth(condition.args[0], env))
        if isinstance(condition, sp.ITE):
            return np.where(*[self.truth(c, env) for c in condition.args])
        if type(condition).__name__ == "IsFinite":
            return np.isfinite(self(condition.args[0], env)[0])
        compare = {sp.StrictLessThan: np.less, sp.StrictGreaterThan: np.greater, sp.LessThan: np.less_equal,
                   sp.GreaterThan: np.greater_equal}[type(condition)]
        return compare(self(condition.lhs, env)[0], self(condition.rhs, env)[0])


STEPS = 60


def step_program(generated_robots, law: str):
    return next(p for p in generated_robots(DEFAULT_ROBOT).result.control_programs if p.spec.name == f"{law}_step")


def tau_bound(program, values: dict, errors: dict) -> tuple[np.ndarray, np.ndarray]:
    """The step's torque and the running error bound of its float evaluation (RunningError
    along the lowered step Program, the bound of tests/test_codegen_agreement.py), over a batch:
    values and errors map each input argument (params, state, t, q, ...) to (steps, size)."""
    evaluator, env = ControlRunningError(U_FLOAT), {}
    for arg in program.spec.inputs:
        for k, symbol in enumerate(arg.symbols):
            env[symbol.name] = (values[arg.name][:, k], errors[arg.name][:, k])
    with np.errstate(all="ignore"):          # a Piecewise's branch not taken may be NaN there
        for symbol, expr in program.temporaries:
            env[symbol.name] = evaluator(expr, env)
        out = [evaluator(e, env) for e in program.outputs[[o.name for o in program.spec.outputs].index("tau")]]
    steps = len(values["t"])
    return tuple(np.stack([np.broadcast_to(pair[i], (steps,)) for pair in out], axis=1) for i in (0, 1))


def loop_inputs(plan, run_) -> dict:
    reference = plan.scenarios[0].reference(run_.t)
    return {"t": run_.t[:, None], "q": run_.measured[:, :2], "dq": run_.measured[:, 2:], "qr": reference.q,
            "dqr": reference.dq, "ddqr": reference.ddq}


def rounding(values: dict) -> dict:
    """The error of each input once rounded to float (none where a float holds it exactly)."""
    return {name: np.where(x.astype(np.float32) == x, 0.0, U_FLOAT * np.abs(x)) for name, x in values.items()}


def worst_ratio_within_the_bound(what: str, single, double, bound) -> float:
    """Asserts |float - double| <= SECOND_ORDER_MARGIN * bound at every step and output (and
    equality where the bound is 0: a torque exact in float, such as the first step's 0 on
    joint 1); prints and returns the worst ratio."""
    difference, exact = np.abs(single - double), bound == 0
    assert np.all(difference[exact] == 0), "a torque the bound says is exact differs"
    ratio = difference[~exact] / (SECOND_ORDER_MARGIN * bound[~exact])
    worst = ratio.max(initial=0.0)
    print(f"\n{what}: |float - double| up to {difference.max():.3g} N m, at most {worst:.3g} of the bound")
    assert worst <= 1.0, f"{what}: |float - double| / bound = {worst:.3g}"
    return worst


@pytest.mark.parametrize("law", ["computed_torque", "pd_gravity"])
def test_float_torques_within_the_float_error_bound_along_the_first_steps(law, generated_robots):
    """The float controller in the closed loop against the double one, step by step: at
    period k the difference of their torques is bounded by the running error bound of the
    float step at the double run's inputs, with the inputs' own error: the float rounding plus
    how far the float run's measurement and held torque have drifted from the double run's.
    Computed torque and PD + gravity are memoryless besides that held torque, so the bound
    holds along the run, not only at its first step."""
    plan = case_a(STEPS * 1e-4, initial=UNSATURATED)
    double, single = run(plan, law, Embedded()), run(plan, law, Embedded(precision="float"))
    params = closed_loop_c.flatten(plan.params["paper"][law])
    held = np.vstack([np.zeros((1, 2)), double.command[:-1]])             # state: tau_prev, then faults
    values = {**loop_inputs(plan, double), "params": np.tile(params, (STEPS, 1)),
              "state": np.column_stack([held, np.zeros(STEPS)])}
    errors = rounding(values)
    errors["q"] = errors["q"] + np.abs(single.measured[:, :2] - double.measured[:, :2])
    errors["dq"] = errors["dq"] + np.abs(single.measured[:, 2:] - double.measured[:, 2:])
    errors["state"][:, :2] += np.abs(np.vstack([np.zeros((1, 2)), single.command[:-1] - double.command[:-1]]))
    expected, bound = tau_bound(step_program(generated_robots, law), values, errors)
    np.testing.assert_allclose(expected, double.command, rtol=1e-12, atol=1e-12)   # the Program is the C's
    assert np.all(np.abs(double.command) < 2.0), "an unsaturated start: the bound is not a clip's"
    worst = worst_ratio_within_the_bound(f"{law} over {STEPS} steps", single.command, double.command, bound)
    assert worst > 1e-3, f"a bound far above the error ({worst:.2g}): a float build in double?"


@pytest.mark.parametrize("law", ["bfasmc_nn", "fntsmc_leso", "ladrc", "computed_torque", "pd_gravity"])
def test_every_laws_first_float_torque_within_the_bound(law, generated_robots):
    """Every law, with its observer and network state: the first step of the float loop
    against the double loop's, both from the state their reset made of the same measurement
    (the double reset's state, each value with its float rounding as its error)."""
    plan = case_a(1e-4, initial=UNSATURATED)
    double, single = run(plan, law, Embedded()), run(plan, law, Embedded(precision="float"))
    params = plan.params["paper"][law]
    state = getattr(python_control(plan.robot), f"{law}_reset")(params, double.measured[0, :2],
                                                                 double.measured[0, 2:])
    values = {**loop_inputs(plan, double), "params": closed_loop_c.flatten(params)[None, :],
              "state": closed_loop_c.flatten(state)[None, :]}
    expected, bound = tau_bound(step_program(generated_robots, law), values, rounding(values))
    np.testing.assert_allclose(expected, double.command, rtol=1e-12, atol=1e-12)
    worst_ratio_within_the_bound(f"{law}'s first step", single.command, double.command, bound)


#: Periods along which a stateful law's float step is checked: LADRC (Table 2 gains) reaches
#: the torque limit at period 80 of the unsaturated start, the others stay below it for 600.
STATEFUL_STEPS = {"bfasmc_nn": 600, "fntsmc_leso": 600, "ladrc": 60}


@pytest.fixture(scope="module")
def float_control(generated_robots):
    """The generated control C of the paper arm compiled with <ROBOT>_USE_FLOAT, through ctypes."""
    return CModule(generated_robots(DEFAULT_ROBOT), "control", single=True)


def step_along(control, law: str, params: dict, inputs: dict) -> tuple[list, np.ndarray, np.ndarray]:
    """A controller stepped from its own reset along given measurements and references: its
    state's field names, its state at each period before the step (flattened) and its torques."""
    state = getattr(control, f"{law}_reset")(params, inputs["q"][0], inputs["dq"][0])
    states, torques = [], []
    for k in range(len(inputs["t"])):
        states.append(closed_loop_c.flatten(state))
        state, tau = getattr(control, f"{law}_step")(params, state, float(inputs["t"][k, 0]),
                                                    *(inputs[name][k] for name in ("q", "dq", "qr", "dqr", "ddqr")))
        torques.append(tau)
    return list(state), np.array(states), np.array(torques)


@pytest.mark.parametrize("law", list(STATEFUL_STEPS))
def test_stateful_float_torques_within_the_float_error_bound_along_the_first_steps(law, generated_robots,
                                                                                  float_control):
    """The laws with an internal state (BFASMC-NN's RBF weights, adaptive gain and phase; the
    LESO of FNTSMC-LESO and LADRC): the float step, from its own reset, driven by the double
    closed loop's measurements, against the double step along the same run. At period k the
    difference of torques is bounded by the running error bound of the float step at the
    double inputs, with as the state's error how far the float state has drifted from the
    double one plus its rounding (as the memoryless test does for the held torque); the
    measurements are the same in both, so their only error is their float rounding and the
    drift is the controller's own. A Piecewise (BFASMC-NN's phase switch, min(|s|, cap)) is
    bounded on the branch the double values take: a float run on the other branch would break
    the bound, so the bound holding is the check that both took the same branch."""
    steps = STATEFUL_STEPS[law]
    plan = case_a(steps * 1e-4, initial=UNSATURATED)
    double = run(plan, law, Embedded())
    params, inputs = plan.params["paper"][law], loop_inputs(plan, double)
    fields, double_states, double_tau = step_along(python_control(plan.robot), law, params, inputs)
    float_fields, float_states, float_tau = step_along(float_control, law, params, inputs)
    assert float_fields == fields and np.array_equal(double_tau, double.command), "the Python step is the loop's"
    values = {**inputs, "params": np.tile(closed_loop_c.flatten(params), (steps, 1)), "state": double_states}
    errors = rounding(values)
    errors["state"] += np.abs(float_states - double_states)
    expected, bound = tau_bound(step_program(generated_robots, law), values, errors)
    np.testing.assert_allclose(expected, double.command, rtol=1e-12, atol=1e-12)   # the Program is the C's
    assert np.all(np.abs(double.command) < 2.0), "an unsaturated run: the bound is not a clip's"
    worst = worst_ratio_within_the_bound(f"{law} over {steps} steps", float_tau, double_tau, bound)
    assert worst > 1e-3, f"a bound far above the error ({worst:.2g}): a float build in double?"


def test_float_and_double_builds_of_the_same_loop_in_one_process():
    """Both libraries loaded side by side: the float one really computes in float (its torques
    differ from the double's at rounding level), the double one is the ideal loop."""
    plan = case_a(0.2, initial=UNSATURATED, disturbances={"torque_noise_std": 0.15})
    double, single = run(plan, "bfasmc_nn", Embedded()), run(plan, "bfasmc_nn", Embedded(precision="float"))
    again = run(plan, "bfasmc_nn", Embedded())
    assert np.array_equal(double.tau, again.tau)
    scale = np.abs(double.tau).max()
    difference = np.abs(single.tau - double.tau).max()
    assert 1e-9 * scale < difference < 1e-2 * scale, f"float vs double: {difference:.3g} of {scale:.3g} N m"
    assert single.final_state.keys() == double.final_state.keys() and single.final_state["faults"] == 0
    for name, value in double.final_state.items():      # the float state struct decoded with float32 reals
        np.testing.assert_allclose(single.final_state[name], value, rtol=1e-2, atol=1e-3, err_msg=name)
    assert np.array_equal(single.tau, single.tau.astype(np.float32)), "a float controller's torques are floats"


def test_a_variant_changes_the_section_and_its_errors_name_it():
    data = {"name": "x", "robot": "paper_arm", "duration": 1.0, "dt": 1e-4,
            "reference": {"type": "sinusoid", "amplitude": 1.0, "frequency": 0.5},
            "embedded": {"precision": "float", "torque_resolution": 0.01},
            "variants": [{"key": "a"}, {"key": "b", "embedded": {"encoder_counts": 4096, "delay": 2}}]}
    first, second = resolve(api.parse_study(data, ".")).scenarios
    assert first.embedded == Embedded("float", torque_resolution=0.01)
    assert second.embedded == Embedded("float", 4096, 2, 0.01)
    data["variants"][1]["embedded"] = {"precision": "single"}
    with pytest.raises(StudyFileError) as error:
        api.parse_study(data, ".")
    assert error.value.field == "variants[1].embedded.precision"


def test_a_study_with_the_section_writes_it_beside_the_ideal_run(tmp_path):
    """metrics.json's controllers.<law>.embedded (the budget's four numbers, or why they are
    missing, and the ideal run) and report.md's section, through the files simulate writes."""
    import json

    from talon_robotics.runtime.embedded import qemu
    study = api.change(api.load_study("case-a-mcu"), duration=1.2, gains=("paper",), controllers={"pd_gravity": {}})
    api.write(api.run(study), tmp_path)
    block = json.loads((tmp_path / "metrics.json").read_text())["controllers"]["pd_gravity"]["embedded"]
    assert block["settings"]["encoder_counts"] == 16384 and block["settings"]["delay"] == 1
    assert set(block["ideal"]["joints"][0]) >= {"rmse_after_1s", "tau_variation_per_s", "saturated_fraction"}
    if qemu.available():
        assert block["measured"] is False and "not found" in block["reason"]
    else:
        assert {"instructions_per_step", "cycles_per_step", "cpu_load", "max_rate_hz"} <= set(block)
        assert block["max_rate_hz"] == pytest.approx(0.5 * 168.0e6 / block["cycles_per_step"])
    report = (tmp_path / "report.md").read_text()
    assert "## On the microcontroller (docs/embedded.md)" in report and "### Cycle budget" in report
