# A study on a robot of your own: every generated controller tracks a 0.5 Hz sinusoid of
# 0.3 rad on each joint, with the gains derived from the robot, under torque noise.
name: three_link_sine
title: "Three-link arm: 0.5 Hz sinusoid"
robot: three_link.yaml             # relative to this file; derived into the cache on first use
gains: robot
reference:
  type: sinusoid
  amplitude: 0.3                   # rad, every joint
  frequency: 0.5                   # Hz
  phase: [0, "pi/2", 0]
  offset: [0, 0.5, -0.5]           # rad: elbow bent, away from the joint limits
duration: 5.0
dt: 1.0e-4
disturbances:
  torque_noise_std: 0.5            # N m
seeds: [0, 1, 2]                   # Monte Carlo: metrics per seed, their mean and std
figures: {layout: per_controller}  # one panel per controller: no law hides another
