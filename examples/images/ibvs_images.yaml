# uvs ibvs's default scene (a fisheye, xi = 1, the target 60 deg off axis) measured on rendered images:
# the eight points are white dots, tracked by vpDot2 from the first frame; the desired image is taught
# (rendered and detected at the desired pose). The run folder adds frames.png, bias.png and run.avi.
name: ibvs-images
measurement:
  source: images
