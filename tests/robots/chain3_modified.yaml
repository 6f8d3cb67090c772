# Synthetic 3-joint arm, modified (Craig) DH.  Row i holds Craig's a_{i-1}, alpha_{i-1}; the
# first row has a non-zero a and alpha, i.e. joint 1's axis is tilted and shifted from the
# base z axis.  Gravity is tilted (an arm on a slope, base frame not level).
name: chain3_modified
dh: modified
gravity: [0.3, -0.5, -9.79]
joints:
  - a: 0.03
    alpha: 0.2
    d: 0.25
    offset: 0.4
    mass: 2.2
    com: [0.02, 0.01, -0.08]
    inertia: [0.018, 0.022, 0.009, -0.0012, 0.0015, 0.0007]
    friction: {viscous: 0.2, coulomb: 0.3}
    limits: {q: [-3.0, 3.0], dq: 2.5, torque: 70}
  - a: 0.06
    alpha: "-pi/2"
    d: 0.08
    offset: "pi/2"
    mass: 3.1
    com: [0.18, -0.01, 0.02]
    inertia: [0.006, 0.042, 0.045, 0.0018, -0.0006, -0.0013]
    friction: {viscous: 0.35, coulomb: 0.1}
  - a: 0.35
    alpha: 0.5
    d: -0.05
    offset: -0.3
    mass: 1.3
    com: [0.1, 0.03, 0.015]
    inertia: [0.0028, 0.0119, 0.0105, -0.0006, 0.0003, 0.0005]
    friction: {viscous: 0.12, coulomb: 0.08}
    limits: {q: [-2.6, 2.6]}
payload: {mass: 0.6, com: [0.05, -0.01, 0.02]}
