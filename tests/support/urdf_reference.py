"""An independent numerical reference for a URDF robot: Pinocchio's own URDF parser
(`buildModelFromUrdf`), every movable joint off the base -> tip path locked at its neutral
value (0) with `buildReducedModel`, and the conventions of the README's "URDF" section:

* q: the movable path joints, base to tip (Pinocchio's order for a serial path; a continuous
  joint's (cos q, sin q) is formed from the angle here);
* end_effector_pose: the tip link's frame in the base link's frame; jacobian: geometric, at
  the tip origin, base-frame axes, linear rows first (LOCAL_WORLD_ALIGNED, rotated into the
  base link's axes);
* gravity is given in the base link frame; friction comes from Pinocchio's damping and
  friction vectors (<dynamics damping friction>).

It never imports Talon's mechanics.
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin


class UrdfReference:
    def __init__(self, urdf_path, base: str | None, tip: str, gravity=(0.0, 0.0, -9.81)):
        full = pin.buildModelFromUrdf(str(urdf_path))
        path = self._path_joint_ids(full, base, tip)
        locked = [jid for jid in range(1, full.njoints) if jid not in path]
        model = pin.buildReducedModel(full, locked, pin.neutral(full)) if locked else full
        self.model, self.data = model, model.createData()
        self.tip = model.getFrameId(tip)
        self.base = model.getFrameId(base) if base else 0
        data = model.createData()
        pin.framesForwardKinematics(model, data, pin.neutral(model))
        self.T_base = data.oMf[self.base].homogeneous if base else np.eye(4)
        R = self.T_base[:3, :3]
        model.gravity = pin.Motion(R @ np.asarray(gravity, float), np.zeros(3))
        self.n = model.nv
        self.viscous = np.array(model.damping, float)
        self.coulomb = np.array(model.friction, float)

    @staticmethod
    def _path_joint_ids(model, base, tip) -> set:
        """Movable joints between the base link and the tip link (frame parents)."""
        jid = model.frames[model.getFrameId(tip)].parentJoint
        stop = model.frames[model.getFrameId(base)].parentJoint if base else 0
        ids = set()
        while jid != stop:
            ids.add(jid)
            jid = model.parents[jid]
        return ids

    def q(self, angles) -> np.ndarray:
        """Pinocchio's configuration for the joint variables (continuous joints as cos, sin)."""
        angles = np.asarray(angles, float).reshape(-1)
        assert angles.shape == (self.n,), angles.shape
        q = pin.neutral(self.model)
        for jid in range(1, self.model.njoints):
            joint = self.model.joints[jid]
            x = angles[joint.idx_v]
            if joint.nq == 2:
                q[joint.idx_q:joint.idx_q + 2] = (np.cos(x), np.sin(x))
            else:
                q[joint.idx_q] = x
        return q

    def mass_matrix(self, q):
        M = pin.crba(self.model, self.data, self.q(q)).copy()
        return np.triu(M) + np.triu(M, 1).T

    def gravity_torque(self, q):
        return pin.computeGeneralizedGravity(self.model, self.data, self.q(q)).copy()

    def coriolis_times_dq(self, q, dq):
        return pin.rnea(self.model, self.data, self.q(q), np.asarray(dq, float), np.zeros(self.n)) \
            - self.gravity_torque(q)

    def coriolis_matrix(self, q, dq):
        return pin.computeCoriolisMatrix(self.model, self.data, self.q(q), np.asarray(dq, float)).copy()

    def friction_torque(self, dq):
        dq = np.asarray(dq, float)
        return self.viscous * dq + self.coulomb * np.sign(dq)

    def inverse_dynamics(self, q, dq, ddq):
        return pin.rnea(self.model, self.data, self.q(q), np.asarray(dq, float),
                        np.asarray(ddq, float)).copy() + self.friction_torque(dq)

    def forward_dynamics(self, q, dq, tau):
        return pin.aba(self.model, self.data, self.q(q), np.asarray(dq, float),
                       np.asarray(tau, float) - self.friction_torque(dq)).copy()

    def end_effector_pose(self, q):
        pin.framesForwardKinematics(self.model, self.data, self.q(q))
        return np.linalg.inv(self.T_base) @ self.data.oMf[self.tip].homogeneous

    def jacobian(self, q):
        J = pin.computeFrameJacobian(self.model, self.data, self.q(q), self.tip,
                                     pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        J = np.asarray(J).reshape(6, self.n)     # one joint: the binding returns a vector
        Rt = self.T_base[:3, :3].T
        return np.vstack([Rt @ J[:3], Rt @ J[3:]])
