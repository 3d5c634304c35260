# IBVS with a hyperbolic-mirror catadioptric camera (unified model, xi = 0.8).
# Only the keys that differ from `uvs ibvs --dump-scenario` are given.
name: ibvs-hyperbolic-mirror
description: Hyperbolic mirror (xi = 0.8), 45 deg start, half a pixel of uniform noise.
seed: 3
camera: {px: 300, py: 300, u0: 400, v0: 300, xi: 0.8, width: 800, height: 600}
initial:
  position: [0.2, 0.1, -0.7]
  axis: [0.2, -1.0, 0.3]
  angle_deg: 45
noise: {model: uniform, amplitude_px: 0.5}
simulation: {convergence_px: 0.6}
