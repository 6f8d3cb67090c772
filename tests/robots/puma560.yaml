# Unimation PUMA 560 as in the Robotics Toolbox for Python, roboticstoolbox.models.DH.Puma560
# (roboticstoolbox-python 1.5.0; Corke & Armstrong-Helouvry 1994): standard DH, link masses m,
# centres of mass r and inertias I (about the COM, axes of frame i), joint limits qlim.
#
# Differences from the toolbox model, because this schema has no field for them:
# * No motor inertia: RTB adds Jm*G^2 to each joint's diagonal inertia; here it is left out
#   (compare with RTB after setting every link's Jm = 0).
# * Friction is referred to the joint (output of the gearbox), the way RTB's Link.friction
#   applies it: viscous = B*G^2 (B is RTB's motor-side viscous coefficient, G the gear ratio)
#   and coulomb = |G| * (|Tc+| + |Tc-|)/2, the mean of RTB's asymmetric motor-side Coulomb
#   pair [Tc+, Tc-], since this model has one symmetric value.  RTB's viscous friction is
#   reproduced exactly; its Coulomb friction only approximately.
# * Link 1 has mass 0 and RTB's I = diag(0, 0.35, 0), which is not the inertia of a real
#   body (0 + 0 < 0.35).  Link 1 only ever turns about z0 = y1, so only Iyy = 0.35 enters the
#   dynamics; Ixx = Izz = 0.2 make it realisable without changing any torque.
# * Link 3's RTB inertia diag(0.066, 0.086, 0.0125) is not realisable either
#   (0.066 + 0.0125 < 0.086); Ixx is raised to 0.074 (a forearm along z3 has Ixx ~ Iyy).
#   This one does change the dynamics: compare with RTB after setting links[2].I likewise.
# * The loader's expressions below ("d": 26.45 inch, limits in degrees, B*G^2) keep RTB's
#   numbers visible and exact.
name: puma560
dh: standard
gravity: [0, 0, -9.81]
joints:
  - a: 0
    alpha: "pi/2"
    d: "26.45*0.0254"          # 0.67183 m, mounting surface to shoulder axis (RTB includes the pedestal)
    mass: 0
    com: [0, 0, 0]
    inertia: [0.2, 0.35, 0.2, 0, 0, 0]
    friction: {viscous: "1.48e-3 * 62.6111**2", coulomb: "62.6111 * (0.395 + 0.435)/2"}
    limits: {q: ["-160*pi/180", "160*pi/180"]}
  - a: 0.4318
    alpha: 0
    d: 0
    mass: 17.4
    com: [-0.3638, 0.006, 0.2275]
    inertia: [0.13, 0.524, 0.539, 0, 0, 0]
    friction: {viscous: "0.817e-3 * 107.815**2", coulomb: "107.815 * (0.126 + 0.071)/2"}
    limits: {q: ["-45*pi/180", "225*pi/180"]}
  - a: 0.0203
    alpha: "-pi/2"
    d: 0.15005
    mass: 4.8
    com: [-0.0203, -0.0141, 0.070]
    inertia: [0.074, 0.086, 0.0125, 0, 0, 0]   # RTB: Ixx = 0.066, see above
    friction: {viscous: "1.38e-3 * 53.7063**2", coulomb: "53.7063 * (0.132 + 0.105)/2"}
    limits: {q: ["-225*pi/180", "45*pi/180"]}
  - a: 0
    alpha: "pi/2"
    d: 0.4318
    mass: 0.82
    com: [0, 0.019, 0]
    inertia: [0.0018, 0.0013, 0.0018, 0, 0, 0]
    friction: {viscous: "71.2e-6 * 76.0364**2", coulomb: "76.0364 * (11.2e-3 + 16.9e-3)/2"}
    limits: {q: ["-110*pi/180", "170*pi/180"]}
  - a: 0
    alpha: "-pi/2"
    d: 0
    mass: 0.34
    com: [0, 0, 0]
    inertia: [0.0003, 0.0004, 0.0003, 0, 0, 0]
    friction: {viscous: "82.6e-6 * 71.923**2", coulomb: "71.923 * (9.26e-3 + 14.5e-3)/2"}
    limits: {q: ["-100*pi/180", "100*pi/180"]}
  - a: 0
    alpha: 0
    d: 0
    mass: 0.09
    com: [0, 0, 0.032]
    inertia: [0.00015, 0.00015, 0.00004, 0, 0, 0]
    friction: {viscous: "36.7e-6 * 76.686**2", coulomb: "76.686 * (3.96e-3 + 10.5e-3)/2"}
    limits: {q: ["-266*pi/180", "266*pi/180"]}
