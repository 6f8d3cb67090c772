# Universal Robots UR5, standard DH.  Kinematics, link masses and centres of mass are those
# of the Robotics Toolbox for Python's roboticstoolbox.models.DH.UR5 (Universal Robots' own
# DH table).  RTB gives no inertias: the ones below are plausible values of the size of UR's
# published URDF (cylinder approximations), with small products of inertia added so that
# every entry of the tensor is exercised.  Friction and the 1 kg payload are plausible, not
# measured.  Limits: UR5 datasheet (+-360 deg, 180 deg/s, rated torques 150/28 N m).
name: ur5
dh: standard
gravity: [0, 0, -9.81]
joints:
  - a: 0
    alpha: "pi/2"
    d: 0.089459
    mass: 3.7
    com: [0, -0.02561, 0.00193]
    inertia: [0.0103, 0.0067, 0.0103, 0.00004, 0.00012, -0.00003]
    friction: {viscous: 1.2, coulomb: 3.0}
    limits: {q: ["-2*pi", "2*pi"], dq: "pi", torque: 150}
  - a: -0.425
    alpha: 0
    d: 0
    mass: 8.393
    com: [0.2125, 0, 0.11336]
    inertia: [0.0151, 0.2269, 0.2269, 0.0011, -0.0002, -0.0062]
    friction: {viscous: 1.4, coulomb: 3.5}
    limits: {q: ["-2*pi", "2*pi"], dq: "pi", torque: 150}
  - a: -0.39225
    alpha: 0
    d: 0
    mass: 2.33
    com: [0.15, 0, 0.0265]
    inertia: [0.0041, 0.0494, 0.0494, 0.0003, 0.0001, -0.0011]
    friction: {viscous: 0.9, coulomb: 2.5}
    limits: {q: ["-2*pi", "2*pi"], dq: "pi", torque: 150}
  - a: 0
    alpha: "pi/2"
    d: 0.10915
    mass: 1.219
    com: [0, -0.0018, 0.01634]
    inertia: [0.0013, 0.0012, 0.0021, 0.00002, -0.00004, 0.00001]
    friction: {viscous: 0.3, coulomb: 1.0}
    limits: {q: ["-2*pi", "2*pi"], dq: "pi", torque: 28}
  - a: 0
    alpha: "-pi/2"
    d: 0.09465
    mass: 1.219
    com: [0, -0.0018, 0.01634]
    inertia: [0.0013, 0.0012, 0.0021, -0.00003, 0.00002, 0.00001]
    friction: {viscous: 0.3, coulomb: 1.0}
    limits: {q: ["-2*pi", "2*pi"], dq: "pi", torque: 28}
  - a: 0
    alpha: 0
    d: 0.0823
    mass: 0.1897
    com: [0, 0, -0.001159]
    inertia: [0.00013, 0.00013, 0.00019, 0.000002, -0.000001, 0.000003]
    friction: {viscous: 0.25, coulomb: 0.8}
    limits: {q: ["-2*pi", "2*pi"], dq: "pi", torque: 28}
payload: {mass: 1.0, com: [0, 0, 0.05]}
