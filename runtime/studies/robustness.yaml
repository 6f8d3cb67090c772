# Case A under one change at a time: plant mismatch, more noise, measurement noise, a weaker
# actuator the controllers are not told about, a measurement dropout, wind.
name: robustness
title: "Robustness study (Case A variants)"
robot: paper_arm
gains: paper
reference:
  type: sinusoid
  amplitude: [1.0, 1.0]
  frequency: [0.5, 0.5]
  phase: [0, "pi/2"]
initial:
  q: ["2.8*(pi/180)", "2.8*(pi/180)"]
  dq: [0, 0]
duration: 15.0
dt: 1.0e-4
disturbances:
  torque_noise_std: 0.15
variants:
  - {key: nominal, title: nominal Case A}
  - {key: mass+30%, title: plant masses and inertias +30 %, plant: {mass_scale: 1.3}}
  - {key: mass-30%, title: plant masses and inertias -30 %, plant: {mass_scale: 0.7}}
  - {key: noise x5, title: torque noise x5 (0.75 N m), disturbances: {torque_noise_std: 0.75}}
  - {key: q noise 1e-4, title: "measurement noise on q, 1e-4 rad", disturbances: {q_noise_std: 1.0e-4}}
  - {key: q noise 1e-3, title: "measurement noise on q, 1e-3 rad", disturbances: {q_noise_std: 1.0e-3}}
  - key: joint-1 limit /2
    title: "joint 1 actuator limit halved (1 N m; the controllers are not told)"
    plant: {torque_limit_scale: [0.5, 1.0]}
  - {key: dropout 50 ms, title: "measurement dropout, 50 ms from t = 5 s (NaN)", disturbances: {dropout: {start: 5.0, duration: 0.05}}}
  - key: wind
    title: "wind torque 0.2 N m + 0.2 N m sin(2 pi 0.5 t)"
    disturbances: {wind: {constant: [0.2, 0.2], amplitude: [0.2, 0.2], frequency: 0.5}}
