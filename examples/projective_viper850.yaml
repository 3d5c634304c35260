# Projective calibration of ViSP's Viper 850 (instead of the PUMA 560 table),
# with five markers, not coplanar, and 0.2 px of noise. Its trial motions (the Viper's defaults:
# sweeps of 60 deg centred near q = 0, 10 deg steps) keep every marker inside both 640 x 480 images.
name: projective-calibration-viper850
description: vpViper850 kinematics, five non-coplanar markers on the flange, sigma 0.2 px.
seed: 4
arm: viper850
markers:
  - [-0.04, -0.06, 0.07]
  - [0.06, -0.03, 0.09]
  - [0.03, 0.05, 0.05]
  - [-0.05, 0.04, 0.11]
  - [0.0, 0.0, 0.14]
noise: {sigma_px: 0.2}
