# The main job (the seed paper's scene, `uvs plan --dump-scenario`) with a Kannala-Brandt fisheye given
# inline: the lifting, the virtual plane, the reconstruction, the planner's image constraints, its
# certificate and the tracking all go through the model. The planner's intrinsics are 3 % off, as K̃ of
# eq. 33 is in the paper's scene.
#   uvs plan examples/plan_kannala_brandt.yaml
#   uvs plan study examples/plan_kannala_brandt.yaml --trials 1000 --seed 7
name: plan-kannala-brandt
description: The seed paper's planning scene seen by an equidistant fisheye (TUM VI's coefficients).
camera: {model: kannala-brandt, fx: 260, fy: 260, cx: 400, cy: 300,
         k1: 0.0034823894022493434, k2: 0.0007150348452162257, k3: -0.0020532361418706202, k4: 0.00020293673591811182,
         width: 800, height: 600}
estimated_camera: {px: 268, py: 253.5, u0: 405, v0: 302}
study: {noise_px: [1, 2, 3]}   # `uvs plan study`: the same set-ups at each noise level
