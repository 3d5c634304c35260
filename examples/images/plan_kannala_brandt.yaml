# The main job on rendered images behind a Kannala-Brandt fisheye: the scene of plan_tags.yaml (the seed
# paper's poses, estimated intrinsics 3 % off and obstacle, five 10 cm AprilTags whose 20 corners are the
# points) seen through the model. The tags are detected in the fisheye's own pixels and matched by id, the
# planner keeps their corners inside its image, and the planned trajectory is tracked on the frames.
name: plan-kannala-brandt-images
tags:
  - {id: 0, centre: [0.238, -0.130, 0.298], facing: [-0.906, 0.364, -0.215], size: 0.10}
  - {id: 1, centre: [0.171, -0.130, 0.572], facing: [-0.815, 0.332, -0.476], size: 0.10}
  - {id: 2, centre: [0.246, 0.000, 0.450], facing: [-0.929, 0.000, -0.371], size: 0.10}
  - {id: 3, centre: [0.266, 0.130, 0.309], facing: [-0.940, -0.337, -0.059], size: 0.10}
  - {id: 4, centre: [0.142, 0.130, 0.562], facing: [-0.708, -0.358, -0.609], size: 0.10}
measurement:
  source: images
camera: {model: kannala-brandt, fx: 260, fy: 260, cx: 400, cy: 300, k1: 0.0034823894022493434, k2: 0.0007150348452162257, k3: -0.0020532361418706202, k4: 0.00020293673591811182, width: 800, height: 600}
estimated_camera: {px: 268, py: 253.5, u0: 405, v0: 302}
