# examples/homography_kannala_brandt.yaml on rendered images: the dots are detected in the fisheye's
# pixels, lifted through the model and re-projected onto its virtual plane.
name: homography-kannala-brandt-images
description: The default homography scene seen by an equidistant fisheye.
camera: {calibration: ../cameras/kannala_brandt_800x600.yaml}
measurement: {source: images}
