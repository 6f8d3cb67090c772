# A 3-joint arm as a user would describe theirs: a base yaw joint, a shoulder and an elbow,
# links of 2.5, 2.0 and 1.0 kg (uniform rods), standard DH, gravity along -z of the base.
name: three_link
dh: standard
gravity: [0, 0, -9.81]
joints:
  - a: 0.0                       # the column, 0.3 m high: frame 1's y axis is the base's z
    alpha: "pi/2"
    d: 0.3
    mass: 2.5
    com: [0, -0.15, 0]
    inertia: [0.01875, 0.002, 0.01875, 0, 0, 0]
    friction: {viscous: 0.1, coulomb: 0.2, static: 0.3}
    limits: {q: [-2.8, 2.8], dq: 3, torque: 30}
  - a: 0.4                       # upper arm
    alpha: 0
    d: 0
    mass: 2.0
    com: [-0.2, 0, 0]
    inertia: [0.002, 0.02667, 0.02667, 0, 0, 0]
    friction: {viscous: 0.1, coulomb: 0.2, static: 0.3}
    limits: {q: [-2.0, 2.0], dq: 3, torque: 60}
  - a: 0.35                      # forearm
    alpha: 0
    d: 0
    mass: 1.0
    com: [-0.175, 0, 0]
    inertia: [0.001, 0.0102, 0.0102, 0, 0, 0]
    friction: {viscous: 0.05, coulomb: 0.1, static: 0.15}
    limits: {q: [-2.5, 2.5], dq: 4, torque: 20}
payload: {mass: 0.2, com: [0, 0, 0]}
