# The paper's scene (uvs plan's default) measured on rendered images through vpDot2, with a camera of twice
# the resolution: the same field of view (K of eq. 32 doubled, 1600x1200). At the paper's 800x600 the pips of
# a die are 4 px apart in the initial image and no blob detector can tell them apart; uvs reports that before
# moving (`uvs plan` with only `measurement: {source: images}`).
name: plan-images-1600x1200
camera: {px: 800, py: 800, u0: 800, v0: 600, xi: 1.0, width: 1600, height: 1200}
estimated_camera: {px: 824, py: 780, u0: 810, v0: 604}
constraints: {image_margin_px: 10}
measurement:
  source: images
  dot_radius_m: 0.004
