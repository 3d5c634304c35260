# The arm servo of ViSP's Viper 850 through the faults of a real cell (docs/faults.md): the stereo frames
# come 2 periods late, 5 % are dropped, 1 % of the marker detections are 20-50 px off, and the drives hold
# every joint to 0.7 rad/s (vpRobotViper850's default maximal rotation velocity, vpRobot::setMaxRotationVelocity)
# and 3 rad/s² (an assumption: ViSP gives the Viper no acceleration limit), each joint clipped on its own.
# `uvs projective servo` runs every loop through them; `uvs projective study` runs each trial without them,
# with them, and with them on the plain controller (compensation: false).
name: projective-servo-viper850-faults
description: vpViper850 kinematics, five markers, 2 periods of latency, 5 % dropped frames, 1 % outliers, the drives' limits.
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
faults:
  latency_periods: 2
  drop_rate: 0.05
  outlier_rate: 0.01
  outlier_px: [20, 50]
  max_joint_speed: 0.7
  max_acceleration: 3
