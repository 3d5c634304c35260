# The main job's guarantee at three noise levels: every drawn set-up of `uvs plan study` run at ±1, ±2 and
# ±3 px of uniform noise (one variant each, the same set-ups and seeds), the truth deciding each trial.
#   uvs plan study examples/plan_study_noise_levels.yaml --trials 1000 --seed 7
study: {noise_px: [1, 2, 3]}
