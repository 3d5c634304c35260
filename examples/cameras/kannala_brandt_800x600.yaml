# A kalibr camchain of an equidistant (Kannala-Brandt) fisheye at 800x600: the distortion coefficients are
# TUM VI's published calibration of its 512x512 fisheye (Usenko et al. 2018), the focal length chosen for
# this sensor: about 176 deg across the image's width, 235 deg across its diagonal.
# `uvs camera examples/cameras/kannala_brandt_800x600.yaml` shows how uvs reads it.
cam0:
  camera_model: pinhole
  intrinsics: [260.0, 260.0, 400.0, 300.0]
  distortion_model: equidistant
  distortion_coeffs: [0.0034823894022493434, 0.0007150348452162257, -0.0020532361418706202, 0.00020293673591811182]
  resolution: [800, 600]
