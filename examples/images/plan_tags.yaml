# The paper's set-up (uvs plan's default: the fisheye camera of eq. 32 at 800x600, its two poses, its obstacle
# on the straight path) with a scene a user would rather track than bare dots: five AprilTags (36h11, 10 cm
# black squares) whose 20 corners are the points. The tags' ids give the correspondences between the two
# views. The views look at the scene from directions some 130 deg apart, so no flat tag faces both; the tags
# stand to the right of the baseline, where it subtends about 90 deg, each facing between the two camera
# centres (35-45 deg from each), at three depths up to 6 cm apart.
name: plan-tags-800x600
description: >-
  The seed paper's camera (xi = 1, K of eq. 32, 800x600), poses, estimated K (eq. 33) and obstacle, with five
  36h11 AprilTags of 10 cm (ids 0-4) instead of the dice: their 20 corners are the points, matched between
  the two views by id. Measured on rendered images through vpDetectorAprilTag.
tags:
  - {id: 0, centre: [0.238, -0.130, 0.298], facing: [-0.906, 0.364, -0.215], size: 0.10}
  - {id: 1, centre: [0.171, -0.130, 0.572], facing: [-0.815, 0.332, -0.476], size: 0.10}
  - {id: 2, centre: [0.246, 0.000, 0.450], facing: [-0.929, 0.000, -0.371], size: 0.10}
  - {id: 3, centre: [0.266, 0.130, 0.309], facing: [-0.940, -0.337, -0.059], size: 0.10}
  - {id: 4, centre: [0.142, 0.130, 0.562], facing: [-0.708, -0.358, -0.609], size: 0.10}
measurement:
  source: images
