# The two-link arm of Chen, Ding, Wu, Wu, "Adaptive Neural Barrier Function-Based Fast
# Terminal Sliding Mode Control for Bionic Aerial Manipulators in Canopy Sampling",
# Aerospace 2026, 13(4), 392: the Table 1 (standard DH) geometry used by the kinematics
# of Case B.
#
# The paper's Table 1 and Section 5 disagree on the link lengths.  Table 1 fits the Case B
# target (0.045, 0.35) and the stated start pose; Section 5 gives the dynamics
# (paper_arm.yaml).  Masses, inertias, friction, limits, payload and gravity are those of
# paper_arm.yaml; see the comments there.
#
# Conventions (Robotics Toolbox for Python): standard DH, SI units, angles in radians; the
# com and inertia of link i are in frame i, which sits at the link's distal end.
name: paper_arm_table1
dh: standard

# Vertical plane of motion, gravity along -y of the base frame (our choice, as in paper_arm).
gravity: [0, -9.8, 0]

joints:
  - a: 0.191
    alpha: 0
    d: 0.081
    offset: 0
    mass: 0.089
    # At the Section 5 distance from joint 1, c1 = 0.05 m: x = c1 - a1.
    com: [-0.141, 0, 0]
    inertia: [9.5e-5, 9.5e-5, 9.5e-5, 0, 0, 0]
    friction: {viscous: 0.002, coulomb: 0.01, static: 0.015}
    limits: {q: [-2.6, 2.6], dq: 10, torque: 2.0}

  - a: 0.318
    alpha: 0
    d: 0
    offset: 0
    mass: 0.227
    # At the Section 5 distance from joint 2, c2 = 0.20 m: x = c2 - a2.
    com: [-0.118, 0, 0]
    inertia: [3.0e-3, 3.0e-3, 3.0e-3, 0, 0, 0]
    friction: {viscous: 0.002, coulomb: 0.01, static: 0.015}
    limits: {q: [-2.6, 2.6], dq: 10, torque: 2.0}

# The end-effector point mass me, at the tip (origin of the last link frame).
payload: {mass: 0.03, com: [0, 0, 0]}
