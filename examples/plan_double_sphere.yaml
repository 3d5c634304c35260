# The main job with a Double Sphere fisheye given inline (see plan_kannala_brandt.yaml).
#   uvs plan study examples/plan_double_sphere.yaml --trials 1000 --seed 7
name: plan-double-sphere
description: The seed paper's planning scene seen by a Double Sphere fisheye (TUM VI's xi and alpha).
camera: {model: double-sphere, fx: 205, fy: 205, cx: 400, cy: 300, xi: -0.17213086034353243,
         alpha: 0.5931177593944744, width: 800, height: 600}
estimated_camera: {px: 211, py: 200, u0: 405, v0: 302}
study: {noise_px: [1, 2, 3]}   # `uvs plan study`: the same set-ups at each noise level
