# The main job on rendered images behind a Kannala-Brandt fisheye, the scene of plan_images.yaml (the seed
# paper's dice at 1600x1200): the dots are detected in the fisheye's pixels, the planner keeps them inside
# its image and apart there, and the planned image trajectory is tracked on the frames.
name: plan-kannala-brandt-images
camera: {model: kannala-brandt, fx: 520, fy: 520, cx: 800, cy: 600,
         k1: 0.0034823894022493434, k2: 0.0007150348452162257, k3: -0.0020532361418706202, k4: 0.00020293673591811182,
         width: 1600, height: 1200}
estimated_camera: {px: 536, py: 507, u0: 810, v0: 604}
constraints: {image_margin_px: 10}
measurement:
  source: images
  dot_radius_m: 0.004
