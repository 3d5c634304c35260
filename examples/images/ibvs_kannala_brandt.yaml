# examples/ibvs_kannala_brandt.yaml on rendered images: the frames are rendered through the Kannala-Brandt
# model and the dots detected in its own pixels, which the controller servos (no undistortion step).
name: ibvs-kannala-brandt-images
description: The default IBVS scene seen by an equidistant fisheye (kalibr camchain, TUM VI's coefficients).
camera: {calibration: ../cameras/kannala_brandt_800x600.yaml}
measurement: {source: images}
