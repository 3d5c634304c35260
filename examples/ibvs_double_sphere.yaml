# The default IBVS scene with a Double Sphere fisheye (kalibr `ds` camchain).
name: ibvs-double-sphere
description: The default IBVS scene seen by a Double Sphere fisheye (kalibr camchain, TUM VI's xi and alpha).
camera: {calibration: cameras/double_sphere_800x600.yaml}
