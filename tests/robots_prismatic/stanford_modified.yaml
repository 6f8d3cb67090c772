# A Stanford-like arm in modified DH: R R P R, the third joint prismatic (along the
# boom), plus a leading prismatic lift joint P: five joints P R R P R, twists of pi/2,
# full inertias and friction on every joint.
name: stanford_modified
dh: modified
gravity: [0, 0, -9.81]
joints:
  - type: prismatic
    a: 0
    alpha: 0
    d: 0.2
    mass: 4.0
    com: [0.01, 0.02, -0.05]
    inertia: [0.05, 0.04, 0.03, 0.001, 0.002, -0.001]
    friction: {viscous: 5.0, coulomb: 2.0}
  - a: 0
    alpha: 0
    d: 0.41
    mass: 9.29
    com: [0, 0.0175, -0.1105]
    inertia: [0.276, 0.255, 0.071, 0.0, 0.0, 0.0]
    friction: {viscous: 0.5, coulomb: 0.3}
  - a: 0
    alpha: "-pi/2"
    d: 0.154
    mass: 5.01
    com: [0, -1.054, 0]
    inertia: [0.108, 0.018, 0.100, 0.001, 0.002, 0.003]
    friction: {viscous: 0.4, coulomb: 0.2}
  - type: prismatic
    theta: "-pi/2"
    a: 0
    alpha: "pi/2"
    d: 0.3
    offset: 0.1
    mass: 4.25
    com: [0, 0, -6.447]
    inertia: [2.51, 2.51, 0.006, 0.0, 0.0, 0.0]
    friction: {viscous: 3.0, coulomb: 1.0}
  - a: 0.02
    alpha: 0.4
    d: 0
    mass: 1.08
    com: [0.01, 0.092, -0.054]
    inertia: [0.002, 0.0015, 0.0012, 0.0001, -0.0002, 0.0003]
    friction: {viscous: 0.1, coulomb: 0.05}
