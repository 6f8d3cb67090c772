"""The physically consistent link parameters (runtime/identify/consistent.py) on a spatial arm:
chain3_standard (twisted axes, off-axis centres of mass, full inertias, friction, a payload
off the last frame's origin).  The identified robot file is derived again and its own
base_parameters() checked against the SDP's: that tests the conversion back to mass, com and
inertia about the com, and the payload taken out of the last link, independently of the
SDP's internals.  And the paper arm's: its robot file's other fields kept, base parameters no
body has pulled back to physical ones."""
import numpy as np
import pytest
import yaml
from support.harness import ROOT, generate_file
from talon_robotics.derive.input.robot import load_robot
from talon_robotics.runtime.identify import consistent
from talon_robotics.runtime.models import embedded, python_model

CHAIN3 = ROOT / "tests" / "robots" / "chain3_standard.yaml"


@pytest.fixture(scope="module")
def chain3(generated_robots):
    return generated_robots(CHAIN3)          # conftest's: derived once per session


def inputs(generated):
    spec = consistent.robot_spec(CHAIN3)
    D = consistent.definition_matrix(generated.folder / f"{generated.name}_base_parameters.json", 3)
    return spec, D


def information_of(beta, relative, absolute):
    """A diagonal information matrix: sigma_k = relative |beta_k| + absolute."""
    return np.diag(1 / (relative * np.abs(beta) + absolute) ** 2)


def chi2(solution, beta_hat, information) -> float:
    residual = solution["beta"] - beta_hat
    return float(residual @ information @ residual)


def test_pseudo_inertia_round_trip():
    """link_fields inverts pseudo_inertia (mass, com, inertia about the com) for a random body."""
    rng = np.random.default_rng(3)
    A = rng.normal(size=(3, 3))
    inertia = A @ A.T + np.trace(A @ A.T) * np.eye(3)          # positive, triangle inequalities hold
    J = consistent.pseudo_inertia(1.7, rng.normal(size=3), inertia)
    fields = consistent.link_fields(J)
    xx, yy, zz, xy, yz, xz = fields["inertia"]
    again = consistent.pseudo_inertia(fields["mass"], fields["com"], [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    np.testing.assert_allclose(again, J, rtol=0, atol=1e-14 * np.max(np.abs(J)))


def test_the_robot_files_own_parameters_come_back(chain3):
    """beta_hat = the truth, which a consistent body has: the SDP returns the robot file's links
    (the prior) to 1e-6, and base parameters within the chi-square the prior may spend (SLACK)."""
    spec, D = inputs(chain3)
    truth = chain3.python().base_parameters()
    information = information_of(truth, 1e-3, 1e-6)
    solution = consistent.solve({"beta": truth, "information": information}, spec, D)
    assert chi2(solution, truth, information) <= consistent.SLACK * (1 + 1e-6)
    priors, _ = consistent.prior_links(spec)
    for J, prior in zip(solution["links"], priors):
        assert np.max(np.abs(J - prior)) <= 1e-6 * np.max(np.abs(prior))


def test_identified_robot_file_derives_to_the_sdps_base_parameters(chain3, tmp_path):
    """beta_hat = the truth with its inertial parameters moved by up to 5 %: the SDP's links are
    physical (pseudo-inertias >= 0) and the identified robot file, derived again, has exactly
    the SDP's base parameters (1e-9 relative), kinematics, limits and payload unchanged."""
    spec, D = inputs(chain3)
    truth = chain3.python().base_parameters()
    rng = np.random.default_rng(11)
    moved = truth.copy()
    moved[:-6] *= 1 + 0.05 * rng.uniform(-1, 1, size=len(truth) - 6)
    solution = consistent.solve({"beta": moved, "information": information_of(moved, 0.01, 1e-4)}, spec, D)
    for J in solution["links"]:
        assert np.min(np.linalg.eigvalsh(J)) >= -1e-9 * np.max(np.abs(J))
    path = tmp_path / "identified.yaml"
    path.write_text(consistent.identified_robot(spec, solution, "a test"))
    identified = generate_file(path, tmp_path / "derived", controllers=())      # its model alone
    scale = np.max(np.abs(truth))
    error = np.max(np.abs(identified.python().base_parameters() - solution["beta"])) / scale
    print(f"\nidentified robot file's base parameters vs the SDP's: {error:.2e} relative")
    assert error <= 1e-9
    original, again = load_robot(CHAIN3), identified.robot
    assert [(j.a, j.alpha, j.d, j.offset, j.limits) for j in again.joints] == \
        [(j.a, j.alpha, j.d, j.offset, j.limits) for j in original.joints]
    assert again.payload == original.payload and again.base == original.base


def test_paper_arm_identified_robot_keeps_the_file_and_stays_physical():
    """identified.yaml keeps the paper arm's kinematics, limits, static friction and payload;
    base parameters no body has (ZZR2 < 0: the inertia about joint 2) are pulled back to the
    nearest consistent ones (ZZR2 >= 0), with every pseudo-inertia positive semidefinite."""
    files = embedded("paper_arm")
    spec = consistent.robot_spec(files.robot_file)
    D = consistent.definition_matrix(files.folder / "paper_arm_base_parameters.json", 2)
    truth = python_model(files).base_parameters()
    information = information_of(truth, 1e-3, 1e-6)
    solution = consistent.solve({"beta": truth, "information": information}, spec, D)
    assert chi2(solution, truth, information) <= consistent.SLACK * (1 + 1e-6)
    robot = yaml.safe_load(consistent.identified_robot(spec, solution, "log.csv"))
    for joint, given in zip(robot["joints"], spec["joints"]):
        kept = ("a", "alpha", "d", "offset", "limits")
        assert {k: joint[k] for k in kept} == {k: given[k] for k in kept}
        assert joint["friction"]["static"] == given["friction"]["static"]
    assert robot["payload"] == spec["payload"] and robot["name"] == "paper_arm_identified"
    impossible = truth * np.array([1, 1, 1, -1, 1, 1, 1, 1, 1, 1])
    pulled = consistent.solve({"beta": impossible, "information": information}, spec, D)
    assert pulled["beta"][3] >= -1e-9
    for J in pulled["links"]:
        assert np.min(np.linalg.eigvalsh((J + J.T) / 2)) >= -1e-9 * np.max(np.abs(J))
