# A KUKA LWR4-like 7-joint arm, standard DH: the LWR4 kinematics of the Robotics Toolbox for
# Python's roboticstoolbox.models.DH.LWR4 (alternating +-pi/2 twists, 0.4 m and 0.39 m
# links), plus a 0.3105 m base height and a 0.078 m flange; offsets on joints 2 and 7.
# RTB gives no dynamics: masses, centres of mass and inertias are plausible LWR4-sized
# values, friction too; limits follow KUKA's datasheet.  Wall-mounted: the base is rotated
# by pi/2 about x (and yawed), so gravity in the base frame is R_base^T (0, 0, -9.81),
# which is (0, -9.81, 0) up to round-off.
name: chain7_standard
dh: standard
gravity: [0, -9.81, 0]
base: {position: [0.0, 0.5, 1.2], rpy: ["pi/2", 0, 0.3]}
joints:
  - a: 0
    alpha: "pi/2"
    d: 0.3105
    mass: 2.7
    com: [0.001, -0.06, 0.015]
    inertia: [0.022, 0.0075, 0.022, 0.0002, 0.0006, -0.0001]
    friction: {viscous: 0.8, coulomb: 0.9}
    limits: {q: ["-170*pi/180", "170*pi/180"], dq: 1.96, torque: 176}
  - a: 0
    alpha: "-pi/2"
    d: 0
    offset: 0.15
    mass: 2.7
    com: [0.0, 0.03, 0.13]
    inertia: [0.024, 0.023, 0.0076, -0.0001, 0.0011, 0.0003]
    friction: {viscous: 0.8, coulomb: 0.9}
    limits: {q: ["-120*pi/180", "120*pi/180"], dq: 1.96, torque: 176}
  - a: 0
    alpha: "-pi/2"
    d: 0.4
    mass: 2.7
    com: [0.0, 0.03, -0.13]
    inertia: [0.024, 0.023, 0.0076, 0.0002, -0.0012, -0.0001]
    friction: {viscous: 0.5, coulomb: 0.6}
    limits: {q: ["-170*pi/180", "170*pi/180"], dq: 2.26, torque: 100}
  - a: 0
    alpha: "pi/2"
    d: 0
    mass: 2.7
    com: [0.0, -0.03, 0.13]
    inertia: [0.024, 0.023, 0.0076, -0.0002, -0.001, 0.0002]
    friction: {viscous: 0.5, coulomb: 0.6}
    limits: {q: ["-120*pi/180", "120*pi/180"], dq: 2.26, torque: 100}
  - a: 0
    alpha: "pi/2"
    d: 0.39
    mass: 1.7
    com: [0.0001, 0.021, -0.076]
    inertia: [0.011, 0.0098, 0.0036, 0.0001, 0.0007, -0.0001]
    friction: {viscous: 0.2, coulomb: 0.3}
    limits: {q: ["-170*pi/180", "170*pi/180"], dq: 2.26, torque: 100}
  - a: 0
    alpha: "-pi/2"
    d: 0
    mass: 1.6
    com: [0.0, 0.0006, 0.0004]
    inertia: [0.0028, 0.0033, 0.0029, 0.00005, -0.0002, 0.00003]
    friction: {viscous: 0.2, coulomb: 0.3}
    limits: {q: ["-120*pi/180", "120*pi/180"], dq: 3.14, torque: 38}
  - a: 0
    alpha: 0
    d: 0.078
    offset: "-pi/4"
    mass: 0.3
    com: [0.0, 0.0, -0.015]
    inertia: [0.0002, 0.0002, 0.0003, 0.00001, 0.00002, -0.00001]
    friction: {viscous: 0.1, coulomb: 0.2}
    limits: {q: ["-170*pi/180", "170*pi/180"], dq: 3.14, torque: 38}
payload: {mass: 1.5, com: [0, 0.02, 0.08]}
