# Case B of the paper (Section 5): motion planning to the leaf.  The dynamics are the Section 5
# arm's; the kinematics (start pose, inverse kinematics of the leaf, workspace, Figure 19) are
# the Table 1 arm's, the only one that fits the stated numbers (docs/paper-notes.md).
name: case-b
title: "Case B: motion planning to the leaf"
paper: case-b
robot: paper_arm
gains: [paper, robot]
reference:
  type: task
  target: [0.045, 0.35]             # m, the leaf in the base plane
  robot: paper_arm_table1           # planned with this arm's analytic inverse kinematics
  elbow: up                         # q2 >= 0: q = (19.0, 96.2) deg
  from: [0, 0]                      # the stretched arm, tip at (0.509, 0) m
  duration: 5.0                     # te of eq. (42)
duration: 5.0
dt: 1.0e-4
disturbances:
  torque_noise_std: 0.15            # "the other initial conditions were the same as in Case A"
seeds: [0]
extras: [workspace, planned_trajectory, arm_animation]   # Figures 11, 12 and 19
