# The main job on rendered images behind a Double Sphere fisheye (see plan_kannala_brandt.yaml).
name: plan-double-sphere-images
tags:
  - {id: 0, centre: [0.238, -0.130, 0.298], facing: [-0.906, 0.364, -0.215], size: 0.10}
  - {id: 1, centre: [0.171, -0.130, 0.572], facing: [-0.815, 0.332, -0.476], size: 0.10}
  - {id: 2, centre: [0.246, 0.000, 0.450], facing: [-0.929, 0.000, -0.371], size: 0.10}
  - {id: 3, centre: [0.266, 0.130, 0.309], facing: [-0.940, -0.337, -0.059], size: 0.10}
  - {id: 4, centre: [0.142, 0.130, 0.562], facing: [-0.708, -0.358, -0.609], size: 0.10}
measurement:
  source: images
camera: {model: double-sphere, fx: 205, fy: 205, cx: 400, cy: 300, xi: -0.17213086034353243, alpha: 0.5931177593944744, width: 800, height: 600}
estimated_camera: {px: 211, py: 200, u0: 405, v0: 302}
