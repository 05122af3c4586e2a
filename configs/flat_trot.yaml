# Trot on flat ground: every estimator, as the reference for the harder scenarios.
dataset:
  simulate:
    scenario: flat_trot
    seed: 0
estimators: [camera, filter, isam2, isam2_online, batch, fixed_lag]
