# The same loop behind a real lens: radial-tangential distortion and skew (the model of cv::omnidir and
# kalibr's omni-radtan). The frames are rendered through the distortion; the measurement undistorts the
# detected centroids to the ideal camera's pixels, so the controller is unchanged.
name: ibvs-images-distorted
camera: {px: 400, py: 400, u0: 400, v0: 300, xi: 1.0, width: 800, height: 600,
         skew: 0.5, distortion: {k1: -0.12, k2: 0.02, p1: 0.001, p2: -0.0005}}
measurement:
  source: images
  # Two points are 5 px apart in the initial image: dots of 5 mm stay apart there and are large enough for
  # vpDot2 (the automatic radius, 0.3 x the smallest separation, gives 4 mm: one pixel where the lens
  # compresses the border, and the tracker takes the neighbour's blob).
  dot_radius_m: 0.005
