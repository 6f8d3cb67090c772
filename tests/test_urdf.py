"""URDF input against Pinocchio's own URDF parser (tests/support/urdf_reference.py): the
generated Python and C of example-robot-data URDFs, a property test over random serial
chains of revolute, prismatic and fixed joints, the UR5 from its URDF against the UR5 of
tests/robots/ur5.yaml, and robot files that point at a URDF."""
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st
from support.harness import ROOT, CModule, comparisons, generate, relative_error
from support.urdf_reference import UrdfReference
from talon_robotics.derive.codegen.backends import BACKENDS
from talon_robotics.derive.codegen.module import Module
from talon_robotics.derive.codegen.render import render_templates, write_files
from talon_robotics.derive.control.gains import joint_box
from talon_robotics.derive.input.robot import RobotFileError, load_robot
from talon_robotics.derive.input.urdf import load_urdf
from talon_robotics.derive.pipeline import MASS_MATRIX_SAMPLES, derive_model
from talon_robotics.runtime.models import import_by_path


def _erd_robots() -> Path:
    """example-robot-data's robots/ folder (a cmeel package: data, no importable module)."""
    from importlib import metadata
    try:
        return Path(metadata.distribution("example-robot-data").locate_file(
            "cmeel.prefix/share/example-robot-data/robots"))
    except metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed (pip install '.[test]')", allow_module_level=True)


ERD = _erd_robots()
TOLERANCE = 1e-9

# (file under example-robot-data's robots/, tip link, what it exercises)
ERD_ROBOTS = {
    "ur5": ("ur_description/urdf/ur5_robot.urdf", "tool0"),                  # fixed joints at both ends, rpy pi/2
    "panda": ("panda_description/urdf/panda.urdf", "panda_link8"),           # fingers (one a mimic) locked, hand merged
    "double_pendulum": ("double_pendulum_description/urdf/double_pendulum_continuous.urdf", None),   # continuous
    "so100": ("so_arm_description/urdf/so100.urdf", None),                   # axes and origins off the coordinate axes
    "kinova": ("kinova_description/robots/kinova.urdf", "j2s6s200_end_effector"),   # three fingers locked
}


def erd_path(key) -> Path:
    return ERD / ERD_ROBOTS[key][0]


@pytest.fixture(scope="module")
def erd_generated(tmp_path_factory):
    """key -> Generated: the model alone (these tests read nothing else; the controllers of a
    URDF arm are derived by test_urdf_floating's whole-pipeline `derive --floating`)."""
    cache = {}

    def get(key):
        if key not in cache:
            robot = load_urdf(erd_path(key), tip=ERD_ROBOTS[key][1])
            cache[key] = generate(robot, tmp_path_factory.mktemp(key), controllers=())
        return cache[key]
    return get


def floored_error(actual, expected) -> float:
    """max|a - e| / max(max|e|, 1): relative, but absolute below 1 (SI units), so that a
    quantity that vanishes by symmetry (G with horizontal axes: Pinocchio's 1e-14 of
    round-off against an exact 0) is not judged relative to its own noise."""
    actual, expected = np.asarray(actual, float), np.asarray(expected, float)
    return float(np.max(np.abs(actual - expected)) / max(float(np.max(np.abs(expected))), 1.0))


def worst_errors(model, ref, n, count=15, seed=5, error=relative_error):
    rng, worst = np.random.default_rng(seed), {}
    for _ in range(count):
        q, dq, ddq, tau = (rng.uniform(-1.5, 1.5, n) for _ in range(4))
        for name, actual, expected in comparisons(model, ref, q, dq, ddq, tau):
            assert np.shape(actual) == np.shape(expected), name
            worst[name] = max(worst.get(name, 0.0), error(actual, expected))
    return worst


def reference(key, generated):
    robot = generated.robot
    return UrdfReference(erd_path(key), None, ERD_ROBOTS[key][1] or _tip_link(key), robot.gravity)


def _tip_link(key):
    import yourdfpy
    model = yourdfpy.URDF.load(str(erd_path(key)), build_scene_graph=False, load_meshes=False)
    parents = {j.parent for j in model.robot.joints}
    (leaf,) = [link.name for link in model.robot.links if link.name not in parents]
    return leaf


@pytest.mark.parametrize("key", ERD_ROBOTS)
def test_python_matches_pinocchio_urdf(key, erd_generated):
    g = erd_generated(key)
    failing = {k: v for k, v in worst_errors(g.python(), reference(key, g), g.robot.dof).items() if v > TOLERANCE}
    assert not failing, failing


@pytest.mark.parametrize("key", ERD_ROBOTS)
def test_c_matches_pinocchio_urdf(key, erd_generated):
    g = erd_generated(key)
    failing = {k: v for k, v in worst_errors(CModule(g), reference(key, g), g.robot.dof).items() if v > TOLERANCE}
    assert not failing, failing


def test_panda_locks_its_fingers_and_says_so(erd_generated):
    robot = erd_generated("panda").robot
    assert robot.dof == 7 and [j.name for j in robot.joints] == [f"panda_joint{i}" for i in range(1, 8)]
    assert len(robot.notes) == 1 and "panda_finger_joint1, panda_finger_joint2" in robot.notes[0]


def test_ur5_from_urdf_agrees_with_the_dh_file(erd_generated, generated_robots):
    """The UR5 of its URDF and of tests/robots/ur5.yaml (UR's DH table) have the same joint
    zeros and signs but different frames: the URDF's base_link is the DH base turned by pi about
    z (and 0.3 mm lower: d1 = 0.089159 against RTB's 0.089459), and tool0 is DH frame 6's
    origin with other axes.  So T_urdf(q) = A T_dh(q) B with A = Tz(-0.0003) Rz(pi) and one
    constant rotation B, and the Jacobians (same point) agree after rotating by Rz(pi).
    The dynamics are not compared: ur5.yaml's inertias are not the URDF's (see its header)."""
    urdf = erd_generated("ur5").python()
    dh = generated_robots(ROOT / "tests" / "robots" / "ur5.yaml").python()
    A = np.diag([-1.0, -1.0, 1.0, 1.0])
    A[2, 3] = 0.089159 - 0.089459      # d1 of the URDF and of ur5.yaml (RTB's table): 0.3 mm apart
    B = np.linalg.inv(A @ dh.end_effector_pose(np.zeros(6))) @ urdf.end_effector_pose(np.zeros(6))
    assert np.allclose(B[:3, 3], 0.0, atol=1e-12), "tool0 is not DH frame 6's origin"
    rng = np.random.default_rng(11)
    R6 = np.kron(np.eye(2), A[:3, :3])
    for _ in range(25):
        q = rng.uniform(-math.pi, math.pi, 6)
        assert relative_error(urdf.end_effector_pose(q), A @ dh.end_effector_pose(q) @ B) < 1e-12
        assert relative_error(urdf.jacobian(q), R6 @ dh.jacobian(q)) < 1e-12


# ---- the property test: random serial chains -----------------------------------------------

def _floats(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False, width=64)


COORDINATE_AXES = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (-1, 0, 0), (0, -1, 0), (0, 0, -1)]
angles = st.one_of(_floats(-math.pi, math.pi), st.sampled_from([0.0, math.pi / 2, -math.pi / 2, math.pi]))
vectors = st.tuples(_floats(-0.5, 0.5), _floats(-0.5, 0.5), _floats(-0.5, 0.5))
axes = st.one_of(st.sampled_from(COORDINATE_AXES),
                 st.tuples(_floats(-1, 1), _floats(-1, 1), _floats(-1, 1)).filter(lambda a: np.linalg.norm(a) > 0.1))


@st.composite
def inertials(draw, massless_allowed=True):
    """A realisable body: principal moments with a + b >= c, turned by a random rotation."""
    if massless_allowed and draw(st.booleans()) and draw(st.booleans()):
        return None      # a link without <inertial>: massless
    a, b = draw(_floats(0.01, 1.0)), draw(_floats(0.01, 1.0))
    c = draw(_floats(abs(a - b), a + b))
    R = _rpy(draw(angles), draw(angles), draw(angles))
    inertia = R @ np.diag([a, b, c]) @ R.T
    return dict(mass=draw(_floats(0.1, 5.0)), xyz=draw(vectors), rpy=(draw(angles), draw(angles), draw(angles)),
                inertia=inertia)


@st.composite
def joints(draw):
    return dict(type=draw(st.sampled_from(["revolute", "continuous", "prismatic", "fixed"])),
                xyz=draw(vectors), rpy=(draw(angles), draw(angles), draw(angles)), axis=draw(axes),
                inertial=draw(inertials()), damping=draw(_floats(0.0, 2.0)), friction=draw(_floats(0.0, 1.0)))


@st.composite
def chains(draw):
    """1-7 joints, at least one movable; the tip link has a body with positive moments, so
    that every joint moves some inertia.  That does not make M regular: joints with dependent
    axes and only massless links between them (two coaxial revolute joints, two parallel
    prismatic ones) cancel, and the test expects derive to refuse those chains."""
    chain = draw(st.lists(joints(), min_size=1, max_size=7).filter(lambda js: any(j["type"] != "fixed" for j in js)))
    chain[-1] = {**chain[-1], "inertial": draw(inertials(massless_allowed=False))}
    return chain


def _rpy(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


INERTIA_ENTRIES = {"ixx": (0, 0), "iyy": (1, 1), "izz": (2, 2), "ixy": (0, 1), "iyz": (1, 2), "ixz": (0, 2)}


def chain_urdf(chain) -> str:
    def triple(v):
        return " ".join(repr(float(x)) for x in v)
    lines = ['<?xml version="1.0"?>', '<robot name="random chain">', '  <link name="link0"/>']
    for i, j in enumerate(chain, start=1):
        body = j["inertial"]
        if body is None:
            lines.append(f'  <link name="link{i}"/>')
        else:
            I = body["inertia"]
            lines += [f'  <link name="link{i}"><inertial>',
                      f'    <origin xyz="{triple(body["xyz"])}" rpy="{triple(body["rpy"])}"/>',
                      f'    <mass value="{body["mass"]!r}"/>',
                      '    <inertia ' + " ".join(f'{k}="{float(I[r, c])!r}"' for k, (r, c) in INERTIA_ENTRIES.items()) + '/>',
                      '  </inertial></link>']
        lines += [f'  <joint name="j{i}" type="{j["type"]}"><parent link="link{i - 1}"/><child link="link{i}"/>',
                  f'    <origin xyz="{triple(j["xyz"])}" rpy="{triple(j["rpy"])}"/>',
                  f'    <axis xyz="{triple(j["axis"])}"/>']
        if j["type"] in ("revolute", "prismatic"):
            lines.append('    <limit lower="-3" upper="3" effort="100" velocity="10"/>')
        if j["type"] != "fixed":
            lines.append(f'    <dynamics damping="{j["damping"]!r}" friction="{j["friction"]!r}"/>')
        lines.append('  </joint>')
    lines.append('</robot>')
    return "\n".join(lines) + "\n"


def model_python(robot, folder: Path):
    """Only the model, only the Python: what the property test needs, fast."""
    programs, _ = derive_model(robot)
    module = Module(robot.name, "model", "test model", tuple(programs), robot.dof)
    write_files(render_templates(BACKENDS["python"], module, robot.source, ""), folder)
    return import_by_path(folder / f"{robot.name}_model.py", f"{robot.name}_model_{folder.name}")


def pinocchio_least_eigenvalue_ratio(ref: UrdfReference, robot) -> float:
    """The least over derive's mass-matrix sample poses (check_mass_matrix's) of Pinocchio's
    smallest eigenvalue of M(q) over its largest diagonal entry."""
    low, high = joint_box(robot)
    poses = np.random.default_rng(0).uniform(low, high, (MASS_MATRIX_SAMPLES, robot.dof))
    ratios = []
    for q in poses:
        M = ref.mass_matrix(q)
        ratios.append(np.linalg.eigvalsh(M)[0] / max(np.abs(np.diag(M)).max(), np.finfo(float).tiny))
    return min(ratios)


def _coaxial_pair():
    """Two coaxial revolute joints with a massless link between them: every pose singular."""
    tip = {"mass": 1.0, "xyz": (0.1, 0.0, 0.0), "rpy": (0.0, 0.0, 0.0), "inertia": np.diag([0.1, 0.2, 0.25])}
    base = {"type": "revolute", "xyz": (0.0, 0.0, 0.0), "rpy": (0.0, 0.0, 0.0), "axis": (0, 0, 1),
            "inertial": None, "damping": 0.0, "friction": 0.0}
    return [base, {**base, "xyz": (0.0, 0.0, 0.3), "inertial": tip}]


# no deadline: one 7-joint chain derives in 5-30 s here and more on a loaded CI machine, and a
# deadline exceeded while shrinking only hides the failure that matters
@settings(max_examples=8, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(chain=chains())
@example(chain=_coaxial_pair())
def test_random_chains_match_pinocchio(chain, tmp_path_factory):
    """derive either matches Pinocchio, or refuses a chain whose M(q) Pinocchio also finds
    singular at derive's sample poses: massless links between dependent axes (two coaxial
    revolute or two parallel prismatic joints), which the generator makes and shrinking
    finds, are refused in one error naming the joints."""
    folder = tmp_path_factory.mktemp("chain")
    path = folder / "chain.urdf"
    path.write_text(chain_urdf(chain))
    robot = load_urdf(path)
    assert robot.name == "random_chain" and robot.dof == sum(j["type"] != "fixed" for j in chain)
    ref = UrdfReference(path, None, f"link{len(chain)}", robot.gravity)
    ratio = pinocchio_least_eigenvalue_ratio(ref, robot)
    # exactly singular chains sit at rounding (about 1e-17), real ones far above 1e-10;
    # derive's threshold (1e-12) lies between, and the rare chain in between says nothing
    assume(not 1e-14 <= ratio <= 1e-10)
    if ratio < 1e-14:
        with pytest.raises(RobotFileError, match=r"M\(q\) is singular"):
            derive_model(robot)
        return
    model = model_python(robot, folder)
    failing = {k: v for k, v in worst_errors(model, ref, robot.dof, count=4, error=floored_error).items() if v > TOLERANCE}
    assert not failing, failing
    # the base-parameter regressor derive built for this chain gives the same inverse dynamics
    # (which Pinocchio has just checked): the grouping and the numeric elimination on random
    # fixed, revolute and prismatic joints with dense rotations
    beta, rng = model.base_parameters(), np.random.default_rng(7)
    for _ in range(4):
        q, dq, ddq = (rng.uniform(-1.5, 1.5, robot.dof) for _ in range(3))
        Y = model.regressor(q, dq, ddq)
        assert Y.shape == (robot.dof, beta.size)
        assert floored_error(Y @ beta, model.inverse_dynamics(q, dq, ddq)) <= TOLERANCE


# ---- robot files that point at a URDF -----------------------------------------------------

def test_robot_file_with_urdf_overrides(tmp_path):
    """friction and limits per joint name, a payload on the tip link, a base pose and the tip
    link, on top of the Panda's URDF."""
    text = f"""urdf: {erd_path('panda')}
name: panda_file
tip: panda_link8
base: {{position: [0.1, 0.2, 0.3], rpy: [0, 0, 0.5]}}
gravity: [0, 0, -9.8]
friction: {{panda_joint2: {{viscous: 0.5, coulomb: 0.25}}}}
limits: {{panda_joint1: {{torque: 12}}}}
payload: {{mass: 1.5, com: [0, 0, 0.1]}}
"""
    (tmp_path / "panda.yaml").write_text(text)
    robot = load_robot(tmp_path / "panda.yaml")
    assert robot.name == "panda_file" and robot.dof == 7 and robot.gravity == (0, 0, -9.8)
    assert robot.joints[1].friction.viscous == 0.5 and robot.joints[1].friction.coulomb == 0.25
    assert robot.joints[0].limits.torque == 12
    assert robot.joints[2].limits.torque == 87          # the URDF's own <limit effort>
    assert robot.payload.mass == 1.5 and robot.base.rpy == (0, 0, 0.5)
