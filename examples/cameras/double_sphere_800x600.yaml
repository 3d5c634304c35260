# A kalibr camchain of a Double Sphere fisheye at 800x600: xi and alpha are TUM VI's published calibration
# of its 512x512 fisheye (Usenko et al. 2018), the focal length chosen for a lens like the Kannala-Brandt
# example's (about 260 px at 60 deg off the axis). The image's corners lie beyond the model's projectable
# cone (125 deg off the axis): they stay black in rendered frames.
cam0:
  camera_model: ds
  intrinsics: [-0.17213086034353243, 0.5931177593944744, 205.0, 205.0, 400.0, 300.0]
  distortion_model: none
  resolution: [800, 600]
