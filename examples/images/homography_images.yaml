# uvs homography's default scene (Vargas and Malis: 7 points on a plane, 36 deg off) measured on rendered
# images: the points are white dots printed on the plane, tracked by vpDot2; the reference image is taught
# (rendered and detected at the reference pose). The noise the stop needs is estimated from the homography's
# residuals, as in the geometric run.
name: homography-images
measurement:
  source: images
