# The homography servo (Vargas and Malis) behind a Kannala-Brandt fisheye: the pixels are lifted through the
# model and re-projected onto its virtual plane, where the homography lives.
name: homography-kannala-brandt
description: The default homography scene seen by an equidistant fisheye.
camera: {calibration: cameras/kannala_brandt_800x600.yaml}
