"""An independent numerical reference for the dynamics of a :class:`derive.robot.Robot`.

Built on Pinocchio, which knows nothing of DH parameters: each DH row becomes one revolute-Z
joint placed so that Pinocchio's joint frame rotates about the same axis as the DH joint,
and each link's inertia is moved from DH frame i into that joint frame.  The project's own
(sympy) derivation is tested against this module, so it follows the conventions of
``derive/robot.py`` exactly:

* standard DH:  ^{i-1}T_i = Rz(q_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i); joint i turns
  about z_{i-1}.  Pinocchio joint i's frame is frame i-1 turned by Rz(offset_i + q_i), so
  frame i sits at Tz(d_i) Tx(a_i) Rx(alpha_i) *after* the joint, in the joint's body.
* modified DH:  ^{i-1}T_i = Rx(alpha_i) Tx(a_i) Rz(q_i + offset_i) Tz(d_i); joint i turns
  about z_i.  Rz and Tz commute, so Pinocchio joint i's frame is DH frame i itself.
* q passed to every method is the DH joint variable *before* the offset: the offset is
  folded into the joint placement, so Pinocchio's q equals the robot's q.
* the payload is a point mass in the last frame, merged into the last body.
* dynamics are in the base frame (gravity is given there); the end-effector pose and the
  Jacobian are in the world frame: T_world = T_base T_0n(q), Jacobian rows rotated by R_base.
"""
from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from talon_robotics.derive.input.robot import Robot


def rot_x(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])


def rot_z(t: float) -> np.ndarray:
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def base_transform(robot: Robot) -> np.ndarray:
    """4x4 pose of the base in the world: R = Rz(psi) Ry(theta) Rx(phi), rpy = (phi, theta, psi)."""
    phi, theta, psi = robot.base.rpy
    T = np.eye(4)
    T[:3, :3] = rot_z(psi) @ rot_y(theta) @ rot_x(phi)
    T[:3, 3] = robot.base.position
    return T


def _se3(R: np.ndarray | None = None, p=(0.0, 0.0, 0.0)) -> pin.SE3:
    return pin.SE3(np.eye(3) if R is None else R, np.asarray(p, dtype=float))


class PinocchioReference:
    """Pinocchio model of a DH robot; every method takes the robot's own joint angles q."""

    def __init__(self, robot: Robot):
        if robot.dh not in ("standard", "modified"):
            raise ValueError(f"unknown DH convention {robot.dh!r}")
        self.robot = robot
        self.n = robot.dof
        self.T_base = base_transform(robot)
        self.R_base = self.T_base[:3, :3]
        self.viscous = np.array([j.friction.viscous for j in robot.joints])
        self.coulomb = np.array([j.friction.coulomb for j in robot.joints])

        model = pin.Model()
        model.name = robot.name
        model.gravity = pin.Motion(np.asarray(robot.gravity, dtype=float), np.zeros(3))
        parent, after_prev = 0, _se3()       # universe joint = base frame 0
        for i, j in enumerate(robot.joints):
            if j.type == "prismatic":
                jid, after = self._add_prismatic(model, parent, after_prev, robot.dh, j, i)
            elif robot.dh == "standard":
                # Joint i turns about z_{i-1}: its frame is frame i-1 (reached through the
                # previous link's fixed part) turned by the offset; frame i follows the joint.
                placement = after_prev * _se3(rot_z(j.offset))
                after = _se3(None, (0, 0, j.d)) * _se3(None, (j.a, 0, 0)) * _se3(rot_x(j.alpha))
            else:
                # Joint i turns about z_i: the whole fixed part precedes it, frame i = joint frame.
                placement = (_se3(rot_x(j.alpha)) * _se3(None, (j.a, 0, 0))
                             * _se3(rot_z(j.offset)) * _se3(None, (0, 0, j.d)))
                after = _se3()
            if j.type != "prismatic":
                jid = model.addJoint(parent, pin.JointModelRZ(), placement, f"joint{i + 1}")
            # Inertia given about the COM in frame i; after.act expresses it in the joint frame.
            body = pin.Inertia(j.mass, np.asarray(j.com, float), np.asarray(j.inertia, float))
            if i == self.n - 1 and robot.payload.mass != 0.0:
                body = body + pin.Inertia(robot.payload.mass, np.asarray(robot.payload.com, float),
                                          np.zeros((3, 3)))
            model.appendBodyToJoint(jid, after.act(body), _se3())
            parent, after_prev = jid, after
        self.ee = model.addFrame(pin.Frame("ee", parent, after_prev, pin.FrameType.OP_FRAME))
        self.model, self.data = model, model.createData()

    @staticmethod
    def _add_prismatic(model, parent, after_prev, dh, j, i):
        """A prismatic DH row: the angle theta is constant and q + offset adds to d.
        standard: Rz(theta) Tz(q + offset + d) Tx(a) Rx(alpha); modified: Rx(alpha) Tx(a)
        Rz(theta) Tz(q + offset + d).  Pinocchio's PZ joint slides along its own z."""
        if dh == "standard":
            placement = after_prev * _se3(rot_z(j.theta)) * _se3(None, (0, 0, j.offset))
            after = _se3(None, (0, 0, j.d)) * _se3(None, (j.a, 0, 0)) * _se3(rot_x(j.alpha))
        else:
            placement = (_se3(rot_x(j.alpha)) * _se3(None, (j.a, 0, 0)) * _se3(rot_z(j.theta))
                         * _se3(None, (0, 0, j.offset + j.d)))
            after = _se3()
        return model.addJoint(parent, pin.JointModelPZ(), placement, f"joint{i + 1}"), after

    # -- helpers ---------------------------------------------------------------------------
    def _v(self, x) -> np.ndarray:
        x = np.asarray(x, dtype=float).reshape(-1)
        if x.shape != (self.n,):
            raise ValueError(f"expected {self.n} values, got {x.shape}")
        return x

    # -- dynamics (base frame) ---------------------------------------------------------------
    def mass_matrix(self, q) -> np.ndarray:
        M = pin.crba(self.model, self.data, self._v(q)).copy()
        # Older Pinocchio fills only the upper triangle (the Python binding of 4.x returns it
        # full); rebuilding from the upper one is right either way.
        return np.triu(M) + np.triu(M, 1).T

    def coriolis_matrix(self, q, dq) -> np.ndarray:
        """Pinocchio's C(q, dq): C dq = Coriolis/centrifugal torque, Mdot - 2C skew."""
        return pin.computeCoriolisMatrix(self.model, self.data, self._v(q), self._v(dq)).copy()

    def gravity_torque(self, q) -> np.ndarray:
        return pin.computeGeneralizedGravity(self.model, self.data, self._v(q)).copy()

    def coriolis_times_dq(self, q, dq) -> np.ndarray:
        q, dq = self._v(q), self._v(dq)
        return pin.rnea(self.model, self.data, q, dq, np.zeros(self.n)) - self.gravity_torque(q)

    def friction_torque(self, dq) -> np.ndarray:
        dq = self._v(dq)
        return self.viscous * dq + self.coulomb * np.sign(dq)   # np.sign(0) == 0

    def inverse_dynamics(self, q, dq, ddq) -> np.ndarray:
        q, dq, ddq = self._v(q), self._v(dq), self._v(ddq)
        return pin.rnea(self.model, self.data, q, dq, ddq).copy() + self.friction_torque(dq)

    def forward_dynamics(self, q, dq, tau) -> np.ndarray:
        q, dq, tau = self._v(q), self._v(dq), self._v(tau)
        return pin.aba(self.model, self.data, q, dq, tau - self.friction_torque(dq)).copy()

    def kinetic_energy(self, q, dq) -> float:
        return float(pin.computeKineticEnergy(self.model, self.data, self._v(q), self._v(dq)))

    def potential_energy(self, q) -> float:
        """V = -sum m_i g . p_ci (base frame), so that gravity_torque = dV/dq."""
        return float(pin.computePotentialEnergy(self.model, self.data, self._v(q)))

    # -- kinematics (world frame) -------------------------------------------------------------
    def end_effector_pose(self, q) -> np.ndarray:
        pin.framesForwardKinematics(self.model, self.data, self._v(q))
        return self.T_base @ self.data.oMf[self.ee].homogeneous

    def jacobian(self, q) -> np.ndarray:
        """Geometric Jacobian of the end-effector origin, [v; w] in world axes."""
        J = pin.computeFrameJacobian(self.model, self.data, self._v(q), self.ee,
                                     pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        R = self.R_base
        return np.vstack([R @ J[:3], R @ J[3:]])


def random_state(robot: Robot, rng: np.random.Generator):
    """(q, dq, ddq, tau): q inside finite limits (else [-pi, pi]), the rest of order 1."""
    n = robot.dof
    lo = np.array([j.limits.q[0] for j in robot.joints], dtype=float)
    hi = np.array([j.limits.q[1] for j in robot.joints], dtype=float)
    # An infinite side becomes +-pi, or one turn from the finite side if that is beyond pi.
    lo, hi = (np.where(np.isfinite(lo), lo, np.minimum(-math.pi, hi - 2 * math.pi)),
              np.where(np.isfinite(hi), hi, np.maximum(math.pi, lo + 2 * math.pi)))
    q = rng.uniform(lo, hi)
    dq_max = np.array([min(1.0, 0.9 * j.limits.dq) for j in robot.joints])
    dq = rng.uniform(-1.0, 1.0, n) * dq_max
    ddq = rng.uniform(-1.0, 1.0, n)
    tau_max = np.array([min(1.0, 0.9 * j.limits.torque) for j in robot.joints])
    tau = rng.uniform(-1.0, 1.0, n) * tau_max
    return q, dq, ddq, tau
