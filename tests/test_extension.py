"""The extension points hold: a new control law is one module plus one registry entry, and it
reaches derive's output, the generated control module, the runtime (both backends) and the
figures with no other edit; a spec or a law that is wrong fails at derivation, naming it."""
from __future__ import annotations

import json
import textwrap
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from talon_robotics.derive.codegen.program import (
    Argument,
    FunctionSpec,
    SpecError,
    lower,
)
from talon_robotics.derive.control import registry
from talon_robotics.derive.control.law import (
    POSITIVE,
    SWITCH,
    ControlLaw,
    ControlSymbols,
    Domain,
    Field,
    LawError,
    between,
    with_defaults,
    wrap_law,
)
from talon_robotics.derive.input.robot import EMBEDDED_ROBOTS
from talon_robotics.derive.mechanics.graph import Graph
from talon_robotics.runtime.models import import_by_path

ROOT = Path(__file__).resolve().parent.parent

LAW_MODULE = '''
"""A PD law with gravity compensation, written as a user would add one."""
from talon_robotics.derive.control.law import ControlLaw, Field


def build(chain, graph, dyn, sym):
    n = sym.n
    law = ControlLaw("test_pd", "test PD (fixture)", "tau = G(q) - kp e - kd e'", n)
    law.params = [Field("kp", (n,), "stiffness [N m/rad]", (20.0,) * n),
                  Field("kd", (n,), "damping [N m s/rad]", (1.0,) * n)]
    law.state = [Field("e", (n,), "diagnostic: tracking error [rad]", reset=(0,) * n)]
    kp, kd = law.param("kp"), law.param("kd")
    e = [q - r for q, r in zip(sym.q, sym.qr)]
    de = [v - r for v, r in zip(sym.dq, sym.dqr)]
    gravity = dyn.gravity_torque()
    law.tau = [gravity[i] - kp[i] * e[i] - kd[i] * de[i] for i in range(n)]
    law.next_state = {"e": e}
    return law
'''


@pytest.fixture
def new_law(tmp_path):
    path = tmp_path / "test_pd_law.py"
    path.write_text(textwrap.dedent(LAW_MODULE))
    module = import_by_path(path, "test_pd_law")
    registry.register(registry.LawEntry("test_pd", "test PD", module.build))     # the one entry
    yield "test_pd"
    registry.unregister("test_pd")


def test_a_new_law_reaches_derive_the_generated_module_the_runtime_and_the_figures(new_law, tmp_path,
                                                                                   monkeypatch, capsys):
    from talon_robotics.derive import cli as derive_cli
    from talon_robotics.runtime import cli as simulate_cli
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("TALON_GENERATED", raising=False)
    assert derive_cli.main([str(p) for p in EMBEDDED_ROBOTS]) == 0
    assert "test_pd_step" in capsys.readouterr().out                       # derive's output
    folder = tmp_path / "generated" / "paper_arm"
    control = import_by_path(folder / "paper_arm_control.py", "paper_arm_control_with_test_pd")
    assert control.LAWS["test_pd"]["label"] == "test PD"
    assert list(control.LAWS)[-1] == "test_pd" and "test_pd_step" in control.__all__
    assert "paper_arm_test_pd_step(" in (folder / "paper_arm_control.h").read_text()
    for backend in ("python", "c"):
        out = tmp_path / f"out_{backend}"
        assert simulate_cli.main(["case-a", "--controller", "all", "--backend", backend, "--duration", "0.3",
                                  "--gains", "paper", "--out", str(out)]) == 0
        metrics = json.loads((out / "metrics.json").read_text())
        assert "test_pd" in metrics["controllers"]                       # "all" includes it
        assert metrics["controllers"]["test_pd"]["label"] == "test PD"
        assert all(j["rmse"] is not None for j in metrics["controllers"]["test_pd"]["joints"])
        assert (out / "e1.png").stat().st_size > 0 and (out / "timeseries_test_pd.csv").exists()
        assert "test PD" in (out / "report.md").read_text()              # labelled in the report


# ---- specs and laws checked when built -----------------------------------------------------

x, y = sp.symbols("u0 u1", real=True)   # not x0: the graph names its intermediates x<k>


def test_an_argument_of_the_wrong_size_is_rejected_with_the_function_name():
    with pytest.raises(SpecError, match=r"function 'f': output 'out' has shape \(2,\) \(size 2\) but 3 expressions"):
        FunctionSpec("f", "doc", (Argument("x", (2,), "in", (x, y)),),
                     (Argument("out", (2,), "out", expressions=(x, y, x + y)),))
    with pytest.raises(SpecError, match=r"function 'g': input 'x' has shape \(3,\) \(size 3\) but 2 symbols"):
        FunctionSpec("g", "doc", (Argument("x", (3,), "in", (x, y)),), ())


def test_an_output_reading_a_symbol_that_is_not_an_input_fails_at_lowering():
    z = sp.Symbol("z", real=True)
    graph = Graph()
    hidden = graph.let(x * z + 1)           # through an intermediate of the graph
    spec = FunctionSpec("h", "doc", (Argument("x", (1,), "in", (x,)),),
                        (Argument("out", (1,), "out", expressions=(hidden,)),))
    with pytest.raises(SpecError, match="function 'h': .*uses z, which is not an input"):
        lower(spec, graph)


def test_duplicate_names_are_rejected():
    with pytest.raises(SpecError, match="function 'k': two inputs are named 'x'"):
        FunctionSpec("k", "doc", (Argument("x", (1,), "in", (x,)), Argument("x", (1,), "in", (y,))), ())
    with pytest.raises(SpecError, match="function 'k': input symbol u0 appears twice"):
        FunctionSpec("k", "doc", (Argument("a", (1,), "in", (x,)), Argument("b", (1,), "in", (x,))), ())


def _law(n=2):
    law = ControlLaw("bad", "bad law", "", n)
    law.params = [Field("k", (n,), "gain", (1.0,) * n)]
    law.state = [Field("e", (n,), "error", reset=(0,) * n)]
    law.tau = [sp.Integer(0)] * n
    law.next_state = {"e": [sp.Integer(0)] * n}
    return law


@pytest.mark.parametrize("break_it, message", [
    (lambda law: law.next_state.pop("e"), "law 'bad': the state update does not set state field 'e'"),
    (lambda law: law.next_state.update(f=[0, 0]), "law 'bad': the state update sets 'f', which is not a state field"),
    (lambda law: law.next_state.update(e=[0]), "law 'bad': the state update of 'e' has 1 values for a field of size 2"),
    (lambda law: setattr(law, "tau", [0]), "law 'bad': the torque has 1 entries for 2 joints"),
    (lambda law: law.params.append(Field("k", (2,), "again", (1.0, 1.0))), "law 'bad': two parameters are named 'k'"),
    (lambda law: law.params.append(Field("m", (2,), "short", (1.0,))), "law 'bad': parameter 'm' has size 2 but 1 default"),
    (lambda law: law.params.append(Field("g", (2,), "exponent", (1.5, 2.0), domain=between(1, 2))),
     r"law 'bad': the default 2 of parameter 'g' is outside its domain \(in \(1, 2\)\)"),
], ids=["missing update", "extra update", "update size", "torque size", "duplicate", "default size",
        "default outside the domain"])
def test_a_law_whose_update_does_not_match_its_state_fails_naming_the_law(break_it, message):
    law = _law()
    break_it(law)
    with pytest.raises(LawError, match=message):
        wrap_law(law, ControlSymbols(2), [1.0, 1.0], 1e-3)


def test_new_defaults_outside_the_domain_fail_naming_the_field():
    law = _law()
    law.params[0] = Field("k", (2,), "gain", (1.0, 1.0), domain=POSITIVE)
    assert with_defaults(law, {"k": [2.0, 3.0]}).params[0].default == (2.0, 3.0)
    with pytest.raises(LawError, match=r"law 'bad': default -1 of 'k' is outside its domain \(> 0\)"):
        with_defaults(law, {"k": [2.0, -1.0]})


def test_domains_contain_and_describe_their_values():
    assert [Domain(0.0).contains(x) for x in (-1e-300, 0.0, 5.0)] == [False, True, True]
    assert [POSITIVE.contains(x) for x in (0.0, 1e-300, float("inf"), float("nan"))] == [False, True, True, False]
    assert [between(1, 2).contains(x) for x in (1.0, 1.5, 2.0)] == [False, True, False]
    assert [SWITCH.contains(x) for x in (0.0, 1.0, 0.5)] == [True, True, False]
    assert (POSITIVE.describe(), Domain(0.0).describe(), between(0, 1).describe(), SWITCH.describe(),
            Domain(high=3.0, high_open=True).describe(), Domain().describe()) == \
        ("> 0", ">= 0", "in (0, 1)", "0 or 1", "< 3", "any real number")
    for domain in (POSITIVE, Domain(0.0), between(1, 2), SWITCH, Domain(-1.0, 2.0, high_open=True)):
        assert Domain.from_dict(domain.as_dict()) == Domain.from_dict(json.loads(json.dumps(domain.as_dict())))
        assert Domain.from_dict(domain.as_dict()).describe() == domain.describe()


def test_every_gain_set_and_search_box_of_the_embedded_arms_lies_in_the_domains():
    """DOMAINS of the checked-in control modules: each arm law's parameters but the RBF
    centres (any real; the layout check orders them) have one, and every gain set and every
    end of every search box of `tune` lies inside."""
    for key in ("paper_arm", "paper_drone_arm"):
        control = import_by_path(ROOT / "generated" / key / f"{key}_control.py", f"domains_{key}")
        for law, fields in control.DOMAINS.items():
            declared = set(control.GAIN_SETS["paper"][law]) | {"dt", "tau_max"}
            assert declared - set(fields) <= {"centre_min", "centre_max"}, (law, declared - set(fields))
            for set_name, gain_set in control.GAIN_SETS.items():
                for name, value in gain_set[law].items():
                    domain = Domain.from_dict(fields[name]) if name in fields else Domain()
                    assert domain.first_outside(np.ravel(value)) is None, (set_name, law, name)
            for name, box in control.TUNABLE.get(law, {}).items():
                ends = np.ravel([box["low"], box["high"]])
                assert Domain.from_dict(fields[name]).first_outside(ends) is None, (law, name)


def test_a_search_box_that_leaves_its_domain_fails_at_derivation():
    control = import_by_path(ROOT / "generated" / "paper_arm" / "paper_arm_control.py", "domains_box")
    entry, robot_set = registry.get("fntsmc_leso"), control.GAIN_SETS["robot"]
    derived = registry.tunable_bounds([entry], robot_set, control.DOMAINS)
    assert derived == {"fntsmc_leso": control.TUNABLE["fntsmc_leso"]}
    narrower = {"fntsmc_leso": {**control.DOMAINS["fntsmc_leso"], "rho": between(0, 0.5).as_dict()}}
    with pytest.raises(LawError, match=r"law 'fntsmc_leso': the search box of 'rho' leaves its domain "
                                       r"\(in \(0, 0.5\)\)"):
        registry.tunable_bounds([entry], robot_set, narrower)


def test_an_unknown_law_name_suggests_the_closest():
    with pytest.raises(LawError, match="unknown controller 'ladcr' \\(did you mean 'ladrc'\\?\\)"):
        registry.get("ladcr")
