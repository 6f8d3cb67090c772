"""`identify fit` (runtime/identify/) on logs made from the generated inverse dynamics of the
paper arm along optimised excitations: noise-free it recovers the robot file's base parameters,
with 0.15 N m torque noise its standard deviations are honest and a held-out trajectory's
torques are predicted at the noise level; bad logs are one clear error."""
import json
import sys

import numpy as np
import pytest
from support.harness import ROOT
from talon_robotics.runtime import excitation, identify
from talon_robotics.runtime.models import import_by_path

NOISE = 0.15           # N m, the torque noise
LIMITS = excitation.Limits(np.full(2, -2.6), np.full(2, 2.6), np.full(2, 10.0), np.full(2, 20.0), np.full(2, 2.0))
PERIOD, HARMONICS, STEP = 4.0, 3, 2e-3


@pytest.fixture(scope="module")
def model():
    return import_by_path(ROOT / "generated" / "paper_arm" / "paper_arm_model.py", "paper_arm_model")


@pytest.fixture(scope="module")
def trajectories(model):
    """Two optimised excitations (different starts): one to fit, one held out."""
    return [excitation.optimise(model, LIMITS, PERIOD, HARMONICS, 60, seed=seed) for seed in (0, 1)]


def log_of(model, trajectory, noise=0.0, rng=None, periods=4) -> dict:
    t = np.arange(0.0, periods * PERIOD, STEP)
    q, dq, ddq = trajectory(t)
    tau = np.array([model.inverse_dynamics(*state) for state in zip(q, dq, ddq)])
    if noise:
        tau = tau + rng.normal(scale=noise, size=tau.shape)
    return {"t": t, "q": q, "dq": dq, "ddq": ddq, "tau": tau}


def write_log(path, log, columns=None):
    n = log["q"].shape[1]
    names = columns or ["t"] + [f"{k}{i + 1}" for k in ("q", "dq", "ddq", "tau") for i in range(n)]
    table = np.column_stack([log["t"]] + [log[k] for k in ("q", "dq", "ddq", "tau")])
    path.write_text(",".join(names) + "\n" + "\n".join(",".join(repr(float(x)) for x in row) for row in table) + "\n")
    return path


def test_noise_free_log_recovers_the_base_parameters(model, trajectories, tmp_path):
    """Through the command: identified.json's values are base_parameters() to 1e-6 relative
    (observed 2e-15: the log is the model itself)."""
    path = write_log(tmp_path / "log.csv", log_of(model, trajectories[0]))
    assert identify.main(["fit", "paper_arm", "--log", str(path), "--out", str(tmp_path / "out")]) == 0
    document = json.loads((tmp_path / "out" / "identified.json").read_text())
    values = np.array([p["value"] for p in document["base_parameters"]])
    truth = model.base_parameters()
    assert [p["name"] for p in document["base_parameters"]] == model.BASE_PARAMETER_NAMES
    assert np.max(np.abs(values - truth)) <= 1e-6 * np.max(np.abs(truth))


def test_noisy_log_sigma_is_honest_and_predicts_held_out_torques(model, trajectories):
    """0.15 N m noise: at least 95 % of the base parameters within 3 sigma of the truth, by the
    fit's own sigma; a held-out trajectory's torques predicted within 1.2x the noise level."""
    rng = np.random.default_rng(2026)
    result = identify.fit(model, log_of(model, trajectories[0], NOISE, rng))
    truth = model.base_parameters()
    z = np.abs(result["beta"] - truth) / result["sigma"]
    print(f"\n|beta - truth| / sigma: {np.array2string(z, precision=2)}")
    assert np.mean(z <= 3) >= 0.95
    held_out = log_of(model, trajectories[1], NOISE, rng, periods=1)
    Y = np.array([model.regressor(*s) for s in zip(held_out["q"], held_out["dq"], held_out["ddq"])])
    rmse = np.sqrt(np.mean((Y @ result["beta"] - held_out["tau"]) ** 2, axis=0))
    print(f"held-out torque RMSE {rmse} N m (noise {NOISE})")
    assert np.all(rmse <= 1.2 * NOISE)
    assert np.all(np.abs(result["rmse"] - NOISE) < 0.1 * NOISE)    # the fit's residual is the noise


def test_without_cvxpy_the_json_is_still_written(model, trajectories, tmp_path, monkeypatch, capsys):
    """identified.yaml needs the SDP; without cvxpy the fit still writes identified.json and the
    report, and says why in one line."""
    monkeypatch.setitem(sys.modules, "cvxpy", None)     # `import cvxpy` raises ImportError
    path = write_log(tmp_path / "log.csv", log_of(model, trajectories[0], periods=1))
    assert identify.main(["fit", "paper_arm", "--log", str(path), "--out", str(tmp_path / "out")]) == 0
    assert "identify: identified.yaml not written: cvxpy is not installed" in capsys.readouterr().out
    assert (tmp_path / "out" / "identified.json").exists() and (tmp_path / "out" / "report.md").exists()
    assert not (tmp_path / "out" / "identified.yaml").exists()


def test_a_simulate_log_needs_its_metrics_or_a_hold(model, trajectories, tmp_path, capsys):
    """simulate's CSV (qr and e columns) away from its metrics.json: the torque hold is unknown."""
    log = log_of(model, trajectories[0], periods=1)
    names = ["t", "qr1", "qr2", "q1", "q2", "dq1", "dq2", "ddq1", "ddq2", "tau1", "tau2"]
    path = tmp_path / "timeseries.csv"
    table = np.column_stack([log["t"], log["q"], log["q"], log["dq"], log["ddq"], log["tau"]])
    path.write_text(",".join(names) + "\n" + "\n".join(",".join(repr(float(x)) for x in r) for r in table) + "\n")
    assert identify.main(["fit", "paper_arm", "--log", str(path), "--out", str(tmp_path / "out")]) == 2
    assert "without its metrics.json beside it: give the torque hold with --hold" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
    assert identify.main(["fit", "paper_arm", "--log", str(path), "--out", str(tmp_path / "out"), "--hold", "0"]) == 0


def test_bad_logs_are_one_error(model, trajectories, tmp_path):
    log = log_of(model, trajectories[0], periods=1)
    few = {k: v[:3] for k, v in log.items()}
    with pytest.raises(identify.LogError, match="equations .* for 10 base parameters"):
        identify.fit(model, few)
    names = ["t", "q1", "q2", "dq1", "dq2", "ddq1", "ddq2", "tau1", "tau2"]
    with pytest.raises(identify.LogError, match="not expected extra"):
        identify.read_log(write_log(tmp_path / "extra.csv", {**log, "tau": np.column_stack([log["tau"], log["t"]])},
                                    names + ["extra"]), 2)
    path = write_log(tmp_path / "nan.csv", log)
    lines = path.read_text().splitlines()
    lines[5] = ",".join(["nan"] * 9)
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(identify.LogError, match="line 6 has a NaN"):
        identify.read_log(path, 2)
    accelerations_only = tmp_path / "ddq_only.csv"
    accelerations_only.write_text("t,q1,q2,ddq1,ddq2,tau1,tau2\n0,0,0,0,0,0,0\n1,0,0,0,0,0,0\n")
    with pytest.raises(identify.LogError, match=r"ddq only with dq"):
        identify.read_log(accelerations_only, 2)
    q_only = {k: log[k] for k in ("t", "q", "tau")}
    with pytest.raises(identify.LogError, match="not between 0 and the log's Nyquist frequency 250 Hz"):
        identify.prepare(q_only, cutoff=300.0)
    with pytest.raises(identify.LogError, match="cannot be negative"):
        identify.prepare(q_only, hold=-1e-3)
    uneven = {**q_only, "t": q_only["t"] + 1e-4 * (np.arange(len(q_only["t"])) % 2)}
    with pytest.raises(identify.LogError, match="needs uniform sampling"):
        identify.prepare(uneven)
    partial = tmp_path / "partial.csv"
    partial.write_text("t,q1,q2,dq1,tau1,tau2\n0,0,0,0,0,0\n1,0,0,0,0,0\n")
    with pytest.raises(identify.LogError, match=r"only some of the dq columns"):
        identify.read_log(partial, 2)


def test_a_still_joint_names_what_cannot_be_identified(model, trajectories):
    """Joint 2 held still: its friction columns are zero, so FV2 and FC2 are named (its link's
    inertial parameters still act on both joints' torques through joint 1's motion)."""
    log = log_of(model, trajectories[0], periods=1)
    log["q"][:, 1], log["dq"][:, 1], log["ddq"][:, 1] = 0.3, 0.0, 0.0
    log["tau"] = np.array([model.inverse_dynamics(*s) for s in zip(log["q"], log["dq"], log["ddq"])])
    with pytest.raises(identify.LogError, match="does not identify") as error:
        identify.fit(model, log)
    assert "FV2" in str(error.value) and "FC2" in str(error.value)
