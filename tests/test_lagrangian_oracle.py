"""derive/mechanics/dynamics.py against closed forms and the naive expanded Lagrangian (support/lagrangian.py).

* The paper arm with every parameter a symbol: M, C, G from Dynamics (composite inertias,
  Echeandia-Wensing Coriolis, subtree first moments) and from the expanded Lagrangian are
  both exactly the paper's eqs. (10)-(12), typos corrected.
* Two 3-joint arms with twists, offsets, off-axis centres of mass and full inertias (one per
  DH convention): the oracle and the generated Python agree numerically.
"""
import numpy as np
import pytest
import sympy as sp
from support.harness import ROOT, relative_error
from support.lagrangian import OracleLink, expanded_lagrangian, oracle_links
from talon_robotics.derive.input.robot import load_robot
from talon_robotics.derive.mechanics.chain import (
    IDENTITY,
    Chain,
    add_point_mass,
    body_from_com,
)
from talon_robotics.derive.mechanics.dh import dh_joint
from talon_robotics.derive.mechanics.dynamics import Dynamics
from talon_robotics.derive.mechanics.graph import Graph
from talon_robotics.derive.mechanics.kinematics import joint_symbols

l1, l2, c1, c2, m1, m2, me, I1, I2, g = sp.symbols("l1 l2 c1 c2 m1 m2 me I1 I2 g", positive=True)
q, dq = joint_symbols(2, "q"), joint_symbols(2, "dq")   # the paper's q1, q2 are q0, q1 here


GRAVITY = (sp.Integer(0), -g, sp.Integer(0))


def symbolic_paper_arm_links() -> list[OracleLink]:
    """Standard DH, a_i = l_i, frame i at the distal end of link i, so the com of link i is at
    x = c_i - l_i; the payload me is a point mass at the origin of frame 2."""
    def body(m, length, c, inertia):
        return body_from_com(m, [c - length, 0, 0], sp.diag(inertia, inertia, inertia).tolist())
    zero = sp.Integer(0)
    return [OracleLink("standard", l1, zero, zero, zero, body(m1, l1, c1, I1)),
            OracleLink("standard", l2, zero, zero, zero, add_point_mass(body(m2, l2, c2, I2), me, [0, 0, 0]))]


def symbolic_paper_arm() -> Chain:
    """The same arm as the chain the mechanics stage derives from."""
    joints = tuple(dh_joint(link.dh, link.a, link.alpha, link.d, link.offset, link.body, 0, 0)
                   for link in symbolic_paper_arm_links())
    return Chain("paper_arm", GRAVITY, joints, IDENTITY)


def closed_form():
    """Eqs. (10)-(12) of the paper with q1 -> q0, q2 -> q1."""
    C1, C2, S2, C12 = sp.cos(q[0]), sp.cos(q[1]), sp.sin(q[1]), sp.cos(q[0] + q[1])
    M12 = I2 + m2 * (c2**2 + l1 * c2 * C2) + me * (l2**2 + l1 * l2 * C2)
    M = sp.Matrix([[I1 + m1 * c1**2 + I2 + m2 * (l1**2 + c2**2 + 2 * l1 * c2 * C2)
                    + me * (l1**2 + l2**2 + 2 * l1 * l2 * C2), M12],
                   [M12, I2 + m2 * c2**2 + me * l2**2]])
    h = (m2 * l1 * c2 + me * l1 * l2) * S2
    C = sp.Matrix([[-h * dq[1], -h * (dq[0] + dq[1])], [h * dq[0], 0]])
    G = sp.Matrix([g * (m1 * c1 * C1 + m2 * (l1 * C1 + c2 * C12) + me * (l1 * C1 + l2 * C12)),
                   g * (m2 * c2 + me * l2) * C12])
    return M, C, G


def derived_by_dynamics(chain):
    graph = Graph()
    dyn = Dynamics(graph, chain, q)
    M, C, G = dyn.mass_matrix(), dyn.coriolis_matrix(dq), dyn.gravity_torque()
    expand = np.vectorize(graph.expand, otypes=[object])
    return sp.Matrix(expand(M)), sp.Matrix(expand(C)), sp.Matrix(expand(G))


def assert_exactly_equal(derived, expected, name):
    for (i, j), e in np.ndenumerate(np.array(expected.tolist(), dtype=object)):
        difference = sp.simplify(derived[i, j] - e)
        assert difference == 0, f"{name}[{i}][{j}]: derived - closed form = {difference}"


@pytest.mark.parametrize("method", [lambda: derived_by_dynamics(symbolic_paper_arm()),
                                    lambda: expanded_lagrangian(symbolic_paper_arm_links(), GRAVITY, q, dq)],
                         ids=["dynamics", "expanded_lagrangian"])
def test_paper_arm_closed_form_is_reproduced_exactly(method):
    derived = method()
    for name, d, e in zip("MCG", derived, closed_form()):
        assert d.shape == e.shape, name
        assert_exactly_equal(d, e, name)


CHAIN3 = [ROOT / "tests" / "robots" / f"chain3_{dh}.yaml" for dh in ("standard", "modified")]


@pytest.mark.parametrize("path", CHAIN3, ids=[p.stem for p in CHAIN3])
def test_chain3_oracle_matches_generated_python(path, generated_robots):
    robot = load_robot(path)
    qs, dqs = joint_symbols(3, "q"), joint_symbols(3, "dq")
    oracle = sp.lambdify([qs, dqs], expanded_lagrangian(oracle_links(robot), robot.gravity, qs, dqs))
    model = generated_robots(path).python()
    rng = np.random.default_rng(7)
    for _ in range(5):
        x, v = rng.uniform(-np.pi, np.pi, 3), rng.uniform(-2, 2, 3)
        M, C, G = (np.asarray(a, float) for a in oracle(x, v))
        generated = model.mass_matrix(x), model.coriolis_matrix(x, v), model.gravity_torque(x)
        for name, actual, expected in zip("MCG", generated, (M, C, G.ravel())):
            error = relative_error(actual, expected)
            assert error <= 1e-10, f"{name} at q = {x}, dq = {v}: relative error {error:.3g}"


def test_numeric_planar_ik_reaches_the_target_and_reports_unreachable_ones():
    """The analytic IK of derive.mechanics.planar_ik evaluated numerically (support.planar_ik):
    both elbows reach the target; a target out of the annulus [|l1 - l2|, l1 + l2] raises
    UnreachableTarget with the reach in the message."""
    import math

    from support.planar_ik import UnreachableTarget, solve_planar_2r
    from talon_robotics.derive.input.robot import EMBEDDED_ROBOTS
    from talon_robotics.derive.mechanics.chain import chain_from_robot
    robot = load_robot(EMBEDDED_ROBOTS[1])                            # Table 1 geometry
    chain = chain_from_robot(robot)
    l1, l2 = robot.joints[0].a, robot.joints[1].a
    for elbow in ("up", "down"):
        q1, q2 = solve_planar_2r(chain, 0.045, 0.35, elbow)
        tip = (l1 * math.cos(q1) + l2 * math.cos(q1 + q2), l1 * math.sin(q1) + l2 * math.sin(q1 + q2))
        assert tip == pytest.approx((0.045, 0.35), abs=1e-12)
        assert (q2 > 0) == (elbow == "up")
    assert math.degrees(solve_planar_2r(chain, 0.045, 0.35)[1]) == pytest.approx(96.2, abs=0.05)
    with pytest.raises(UnreachableTarget, match="outside the annulus"):
        solve_planar_2r(chain, 0.6, 0.0)
