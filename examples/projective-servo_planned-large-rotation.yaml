# A 0.38 m, 38 deg alignment (joint 6 turns 51 deg) from which the direct law stops in a local minimum,
# with the plate turned the wrong way. goal_path: planned estimates the goal configuration from the
# goal images with the projective model alone (image inverse kinematics), follows a quintic in joint
# space while tracking the model's predicted images, then regulates on the goal images. The baselines
# stay direct: from here the miscalibrated metric law at 1x happens to flow around the minimum the
# exact Jacobian's flow falls into (at 2x it stalls against joint 3's limit); Broyden takes 70 s.
name: projective-servo-planned-large-rotation
description: PUMA 560, goal images 144 px away; planned goal path against the direct baselines.
goal_deg: [-15, -5, 40, -10, -60, 80]
gains: [0.25, 0.5, 1.0]
control: {goal_path: planned}
