# examples/ibvs_double_sphere.yaml on rendered images: the frames are rendered through the Double Sphere
# model (its corners beyond the projectable cone stay black) and the dots detected in its own pixels.
name: ibvs-double-sphere-images
description: The default IBVS scene seen by a Double Sphere fisheye (kalibr camchain, TUM VI's xi and alpha).
camera: {calibration: ../cameras/double_sphere_800x600.yaml}
measurement: {source: images}
