# The scene of uvs plan's default (the seed paper's example: 15 points of dice, a fisheye with xi = 1 and K
# of eq. 32) as an uvs ibvs scenario, for `uvs bias`: the centroid bias of its dots across the image, at the
# range of its points at the desired pose. Its loops are plain IBVS from the initial to the desired pose
# (126 deg about y), the motion the paper plans a path for: `uvs bias` reports what they do.
name: plan-scene
camera: {px: 400, py: 400, u0: 400, v0: 300, xi: 1, width: 800, height: 600}
points: [
  [-0.1, 0.06, 0.335],
  [0.0682938, 0.056, 0.321296],
  [0.0946052, 0.084, 0.311719],
  [0.00320569, -0.059, 0.409848],
  [0.0139303, -0.045, 0.400849],
  [0.0246549, -0.031, 0.39185],
  [-0.108651, -0.104, 0.479624],
  [-0.0946506, -0.104, 0.455376],
  [-0.108651, -0.076, 0.479624],
  [-0.0946506, -0.076, 0.455376],
  [0.0729487, -0.074, 0.459446],
  [0.0778109, -0.074, 0.431871],
  [0.0753798, -0.06, 0.445659],
  [0.0729487, -0.046, 0.459446],
  [0.0778109, -0.046, 0.431871]]
initial: {position: [0, 0, 0], axis: [0, 0, 1], angle_deg: 0}
desired: {position: [-0.22, 0, 0.6], axis: [0, 1, 0], angle_deg: 125.9991487}
perspective_baseline: false
