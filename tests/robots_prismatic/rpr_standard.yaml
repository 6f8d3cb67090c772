# Synthetic R-P-R arm, standard DH, with a prismatic joint in the middle (constant angle
# theta, offset added to d), off-axis centres of mass, full inertias, friction, a payload and
# a shifted, rotated base: every term of the prismatic dynamics is exercised.
name: rpr_standard
dh: standard
gravity: [1.9489461350995507, -0.9598437050211786, -9.566420909849816]
base: {position: [0.1, -0.2, 0.3], rpy: [0.1, 0.2, 0.3]}
joints:
  - a: 0.05
    alpha: "pi/2"
    d: 0.3
    offset: 0.2
    mass: 2.0
    com: [0.01, -0.12, 0.02]
    inertia: [0.021, 0.012, 0.019, 0.0011, -0.0017, 0.0008]
    friction: {viscous: 0.3, coulomb: 0.2}
  - type: prismatic
    theta: 0.4
    a: 0.1
    alpha: 0.3
    d: 0.05
    offset: 0.15
    mass: 3.5
    com: [-0.02, 0.01, -0.13]
    inertia: [0.008, 0.061, 0.058, -0.0021, 0.0009, 0.0016]
    friction: {viscous: 2.5, coulomb: 1.5}
    limits: {q: [0.0, 0.5], dq: 1, torque: 200}
  - a: 0.3
    alpha: "-pi/2"
    d: -0.04
    offset: 0.1
    mass: 1.5
    com: [-0.12, 0.02, -0.01]
    inertia: [0.0031, 0.0152, 0.0143, 0.0007, -0.0004, -0.0009]
    friction: {viscous: 0.1, coulomb: 0.05}
payload: {mass: 0.4, com: [0.02, 0.0, 0.03]}
