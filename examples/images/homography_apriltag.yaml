# uvs homography with its natural target: one AprilTag (36h11, id 0) on the plane of the default scene,
# the four corners of its black square detected by vpDetectorAprilTag in every frame. The tag replaces the
# seven points: on their plane, centred on them, 0.24 m wide. Four points leave the homography no residual to
# estimate the noise from, so the stop is given the corners' noise (0.05 px, measured on rendered tags).
name: homography-apriltag
measurement:
  source: images
  detector: apriltag
control:
  detection:
    noise_px: 0.05
