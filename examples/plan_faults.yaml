# The paper's plan (the defaults) tracked through the faults of a real cell (docs/faults.md): frames 2
# periods late, 5 % dropped, 1 % of the detections 20-50 px off, and the Viper 850's Cartesian limits as
# vpRobotViper850 sets them by default (vpRobot: 0.2 m/s, 0.7 rad/s), each axis clipped on its own by the
# drives, with accelerations of 1 m/s² and 3 rad/s² (an assumption: ViSP gives none). The controller
# predicts over the latency, weights the detections robustly and scales its twist to the limits, retiming
# the plan. `uvs plan study examples/plan_faults.yaml --trials 1000` runs each drawn set-up without the
# faults, with them, and with them on the plain controller (compensation: false).
seed: 7
faults:
  latency_periods: 2
  drop_rate: 0.05
  outlier_rate: 0.01
  outlier_px: [20, 50]
  max_speed: [0.2, 0.7]
  max_acceleration: [1, 3]
