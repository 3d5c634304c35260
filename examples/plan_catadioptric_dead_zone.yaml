# Path planning for a hyperbolic-mirror catadioptric camera (xi = 0.8) whose
# image has a blind spot (the reflection of the camera itself) of 15 px
# radius around the principal point: the plan keeps every point outside it.
# Only the keys that differ from `uvs plan --dump-scenario` are given.
name: plan-catadioptric-dead-zone
description: >
  The default dice scene seen by a catadioptric camera (xi = 0.8, K of eq. 32,
  800x600) with a 15 px dead zone around (u0, v0); estimated K of eq. 33 and
  uniform noise in [-1, 1] px in the real run.
seed: 2
camera: {xi: 0.8}
dead_zone_px: 15
