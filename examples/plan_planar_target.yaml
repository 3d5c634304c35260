# Path planning with a planar target: twelve points on one plane, so that the
# relative pose comes from the homography (pose_estimation: auto detects the
# plane). Every decomposition the images and visibility allow is kept as a
# hypothesis the plan must be safe for (plane_normal: [x, y, z] would state the
# normal and keep one). The object is known here: the plan is metric, and the
# bundle adjustment fits the rigid object (pose_refinement: free_points would
# leave its points free and use the object for the scale only).
#   uvs plan examples/plan_planar_target.yaml
#   uvs plan study examples/plan_planar_target.yaml --trials 1000   (at 1 and 2 px)
name: plan-planar-target
description: >
  Twelve points on a 0.13 x 0.12 m plane about 0.42 m in front of the initial
  fisheye camera, turned 63 deg about the vertical so that it faces both
  cameras; the paper's desired pose, an obstacle on the straight path; scale
  known.
seed: 5
scale: known
study: {noise_px: [1, 2]}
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
