# The homography servo (Vargas-Malis, switching mode) through the faults of a real cell (docs/faults.md):
# frames 2 periods late, 5 % dropped, 1 % of the detections 20-50 px off, and the Viper 850's Cartesian
# limits as vpRobotViper850 sets them by default (0.2 m/s, 0.7 rad/s), each axis clipped by the drives,
# with accelerations of 1 m/s² and 3 rad/s² (an assumption). The controller predicts its task over the
# latency, estimates the homography on the largest consensus, and scales its twist to the limits.
# `uvs homography study examples/homography_faults.yaml --trials 1000` runs each start without the faults,
# with them, and with them on the plain controller, at every noise level and mode.
seed: 7
faults:
  latency_periods: 2
  drop_rate: 0.05
  outlier_rate: 0.01
  outlier_px: [20, 50]
  max_speed: [0.2, 0.7]
  max_acceleration: [1, 3]
