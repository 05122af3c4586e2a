# Slip threshold v_slip (default 0.07 m/s; the starting design's reference 0.15 m/s, docs/frontend.md §4.2) on the slippery sheet, with and
# without the camera: how much the slip test matters, and where false alarms start.
# Run: muse-graph sweep configs/sweeps/slip_threshold.yaml [--workers 2]
base: ../rocks_slippery.yaml
set:
  estimators: [filter, isam2]
grid:
  frontend.slip.v_slip: [0.05, 0.15, 0.3, 0.6]
variants:
  camera:
    - {frontend.camera: true, backend.camera.mode: between}
    - {frontend.camera: false, backend.camera.mode: "off"}
recordings:
  # 25 s: rocks from ~6 s, the slippery sheet from ~16 s
  - simulate: {scenario: rocks_slippery_trot, duration: 25.0}
    seeds: [0, 1]
metrics: [ate_trans_rmse_m, rpe_trans_rmse_m, drift_pct, vel_rmse_mps]
figure: {x: frontend.slip.v_slip, log_x: true}
