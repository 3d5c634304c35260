# The main job on rendered images behind a Double Sphere fisheye (see plan_kannala_brandt.yaml).
name: plan-double-sphere-images
camera: {model: double-sphere, fx: 410, fy: 410, cx: 800, cy: 600, xi: -0.17213086034353243,
         alpha: 0.5931177593944744, width: 1600, height: 1200}
estimated_camera: {px: 422, py: 400, u0: 810, v0: 604}
constraints: {image_margin_px: 10}
measurement:
  source: images
  dot_radius_m: 0.004
