# The default IBVS scene (`uvs ibvs --dump-scenario`) with a Kannala-Brandt fisheye read from its kalibr
# calibration file: the controller servos the model's own normalised coordinates with their interaction
# matrix (CentralCamera::interactionMatrix), no unified model in between.
name: ibvs-kannala-brandt
description: The default IBVS scene seen by an equidistant fisheye (kalibr camchain, TUM VI's coefficients).
camera: {calibration: cameras/kannala_brandt_800x600.yaml}
