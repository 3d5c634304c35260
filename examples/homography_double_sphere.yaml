# The homography servo behind a Double Sphere fisheye (see homography_kannala_brandt.yaml).
name: homography-double-sphere
description: The default homography scene seen by a Double Sphere fisheye.
camera: {model: double-sphere, fx: 205, fy: 205, cx: 400, cy: 300, xi: -0.17213086034353243,
         alpha: 0.5931177593944744, width: 800, height: 600}
