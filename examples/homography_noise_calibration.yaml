# Switching homography servoing with pixel noise and a miscalibrated camera:
# the controller normalises the pixels with a focal length 3 % too long and a
# principal point 4 px off. The task cannot reach 1e-6 under noise, so the
# convergence threshold is raised.
name: homography-noise-calibration-error
description: The default target and start, 0.2 px uniform noise, 3 % focal and 4 px principal-point error.
seed: 11
estimated_camera: {px: 412, py: 412, u0: 324, v0: 240}
noise: {model: uniform, amplitude_px: 0.2}
simulation: {convergence: 0.02}
