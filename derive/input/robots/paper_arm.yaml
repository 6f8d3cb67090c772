# The two-link arm of Chen, Ding, Wu, Wu, "Adaptive Neural Barrier Function-Based Fast
# Terminal Sliding Mode Control for Bionic Aerial Manipulators in Canopy Sampling",
# Aerospace 2026, 13(4), 392: the Section 5 dynamics used by Cases A and B.
#
# The paper's Table 1 and Section 5 disagree on the link lengths; this file uses Section 5
# (l1 = 0.113 m, l2 = 0.400 m), which gives the dynamics.  paper_arm_table1.yaml has the
# Table 1 geometry used by the kinematics of Case B.
#
# Conventions (Robotics Toolbox for Python): standard DH, SI units, angles in radians; the
# com and inertia of link i are in frame i, which sits at the link's distal end.
name: paper_arm
dh: standard

# The paper never states the plane of motion.  We choose a vertical plane, gravity along -y
# of the base frame, so G is not zero and the controllers have work to do.
gravity: [0, -9.8, 0]

joints:
  - a: 0.113
    alpha: 0
    d: 0
    offset: 0
    mass: 0.089
    # c1 = 0.05 m from joint 1; frame 1 is at the link's distal end, so x = c1 - l1.
    com: [-0.063, 0, 0]
    # I1 is about the joint axis z.  The x and y moments do not enter planar motion; they
    # are set equal to it so the tensor is physically realisable.
    inertia: [9.5e-5, 9.5e-5, 9.5e-5, 0, 0, 0]
    # The paper gives no friction values: small, documented choices.
    friction: {viscous: 0.002, coulomb: 0.01, static: 0.015}
    # torque: about 2x the arm's peak gravity torque of 0.89 N m at joint 1.
    limits: {q: [-2.6, 2.6], dq: 10, torque: 2.0}

  - a: 0.400
    alpha: 0
    d: 0
    offset: 0
    mass: 0.227
    # c2 = 0.20 m from joint 2: x = c2 - l2.
    com: [-0.2, 0, 0]
    inertia: [3.0e-3, 3.0e-3, 3.0e-3, 0, 0, 0]
    friction: {viscous: 0.002, coulomb: 0.01, static: 0.015}
    limits: {q: [-2.6, 2.6], dq: 10, torque: 2.0}

# The end-effector point mass me, at the tip (origin of the last link frame).
payload: {mass: 0.03, com: [0, 0, 0]}
