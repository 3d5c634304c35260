# Path planning with a planar target: twelve points on one plane, so that the
# relative pose comes from the homography (pose_estimation: auto detects the
# plane; of its two valid decompositions the one whose plane faces the
# initial camera is kept). The object size is known here: the plan is metric.
name: plan-planar-target
description: >
  Twelve points on a 0.13 x 0.12 m plane about 0.42 m in front of the initial
  fisheye camera, turned 63 deg about the vertical so that it faces both
  cameras; the paper's desired pose, an obstacle on the straight path; scale
  known.
seed: 5
scale: known
points:
  - [-0.06, -0.06, 0.5388]
  - [-0.02, -0.06, 0.4596]
  - [0.02, -0.06, 0.3804]
  - [0.06, -0.06, 0.3012]
  - [-0.06, 0.0, 0.5388]
  - [-0.02, 0.0, 0.4596]
  - [0.02, 0.0, 0.3804]
  - [0.06, 0.0, 0.3012]
  - [-0.06, 0.06, 0.5388]
  - [-0.02, 0.06, 0.4596]
  - [0.02, 0.06, 0.3804]
  - [0.06, 0.06, 0.3012]
