"""Mechanics stage: the chain of joints (constant transform, motion about z, constant
transform), the expression graph and spatial algebra, kinematics, dynamics and the model's
function specs."""
