# Franka Emika Panda, modified (Craig) DH, exactly the Robotics Toolbox for Python's
# roboticstoolbox.models.DH.Panda: kinematics, joint limits, link masses, centres of mass
# and inertias (RTB's values, after Gaz et al., IEEE RA-L 2019).  As in RTB, row 7 carries
# d = 0.107, so frame 7 (the end-effector frame here) is the flange; RTB's extra tool
# transform (hand, Rz(-pi/4) Tz(0.103)) is not part of this model.  The payload stands in
# for the Franka hand (0.73 kg, centre of mass near the flange).  Friction is plausible,
# not identified; velocity and torque limits are Franka's datasheet values.
name: panda
dh: modified
gravity: [0, 0, -9.81]
joints:
  - a: 0
    alpha: 0
    d: 0.333
    mass: 4.970684
    com: [0.003875, 0.002081, 0]
    inertia: [0.70337, 0.70661, 0.009117, -0.000139, 0.019169, 0.006772]
    friction: {viscous: 0.6, coulomb: 0.55}
    limits: {q: [-2.8973, 2.8973], dq: 2.175, torque: 87}
  - a: 0
    alpha: "-pi/2"
    d: 0
    mass: 0.646926
    com: [-0.003141, -0.02872, 0.003495]
    inertia: [0.007962, 0.02811, 0.025995, -0.003925, 0.000704, 0.010254]
    friction: {viscous: 0.6, coulomb: 0.85}
    limits: {q: [-1.7628, 1.7628], dq: 2.175, torque: 87}
  - a: 0
    alpha: "pi/2"
    d: 0.316
    mass: 3.228604
    com: [0.027518, 0.039252, -0.066502]
    inertia: [0.037242, 0.036155, 0.01083, -0.004761, -0.012805, -0.011396]
    friction: {viscous: 0.5, coulomb: 0.65}
    limits: {q: [-2.8973, 2.8973], dq: 2.175, torque: 87}
  - a: 0.0825
    alpha: "pi/2"
    d: 0
    mass: 3.587895
    com: [-0.05317, 0.104419, 0.027454]
    inertia: [0.025853, 0.019552, 0.028323, 0.007796, 0.008641, -0.001332]
    friction: {viscous: 0.5, coulomb: 1.2}
    limits: {q: [-3.0718, -0.0698], dq: 2.175, torque: 87}
  - a: -0.0825
    alpha: "-pi/2"
    d: 0.384
    mass: 1.225946
    com: [-0.011953, 0.041065, -0.038437]
    inertia: [0.035549, 0.029474, 0.008627, -0.002117, 0.000229, -0.004037]
    friction: {viscous: 0.2, coulomb: 0.8}
    limits: {q: [-2.8973, 2.8973], dq: 2.61, torque: 12}
  - a: 0
    alpha: "pi/2"
    d: 0
    mass: 1.666555
    com: [0.060149, -0.014117, -0.010517]
    inertia: [0.001964, 0.004354, 0.005433, 0.000109, 0.000341, -0.001158]
    friction: {viscous: 0.2, coulomb: 0.3}
    limits: {q: [-0.0175, 3.7525], dq: 2.61, torque: 12}
  - a: 0.088
    alpha: "pi/2"
    d: 0.107
    mass: 0.735522
    com: [0.010517, -0.004252, -0.045403]
    inertia: [0.012516, 0.010027, 0.004815, -0.000428, -0.000741, -0.001196]
    friction: {viscous: 0.1, coulomb: 0.55}
    limits: {q: [-2.8973, 2.8973], dq: 2.61, torque: 12}
payload: {mass: 0.73, com: [-0.01, 0, 0.03]}
