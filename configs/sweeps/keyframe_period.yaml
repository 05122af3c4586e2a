# Smoother keyframe spacing (docs/backend.md §3, default 0.1 s): accuracy against runtime. The
# filter does not depend on it and is the reference line.
# Run: muse-graph sweep configs/sweeps/keyframe_period.yaml [--workers 2]
base: ../default.yaml
set:
  estimators: [filter, isam2, batch]
grid:
  backend.keyframe_period: [0.05, 0.1, 0.2, 0.4]
recordings:
  - simulate: {scenario: flat_trot, duration: 20.0}
    seeds: [0, 1]
metrics: [ate_trans_rmse_m, ate_rot_rmse_deg, rpe_trans_rmse_m, runtime_s]
figure: {x: backend.keyframe_period, log_x: true}
