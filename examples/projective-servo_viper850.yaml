# Projective servoing of ViSP's Viper 850 (instead of the PUMA 560 table), calibrated first with
# five non-coplanar markers: a 0.37 m, 48 deg alignment given by images only, with the baselines.
name: projective-servo-viper850
description: vpViper850 kinematics, five non-coplanar markers on the flange, a 6-dof alignment by images only.
arm: viper850
markers:
  - [-0.04, -0.06, 0.07]
  - [0.06, -0.03, 0.09]
  - [0.03, 0.05, 0.05]
  - [-0.05, 0.04, 0.11]
  - [0.0, 0.0, 0.14]
start_deg: [15, -10, 20, 20, 10, 10]
goal_deg: [-15, 10, 0, -20, 40, 50]
gains: [0.5, 1.0]
