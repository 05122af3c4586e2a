# Trot over rocks with slippery patches (the paper's Fig. 2, right), camera on, slip
# detection on (the slip settings written out because this is the ablation's baseline; the starting design's
# reference v_slip is 0.15 m/s, see configs/sweeps/slip_threshold.yaml).
dataset:
  simulate:
    scenario: rocks_slippery_trot
    seed: 0
frontend:
  camera: true
  slip:
    enabled: true
    v_slip: 0.07
    v_slip_leave: 0.03
    n_debounce: 2
    slip_covariance_gain: 1000.0
estimators: [camera, filter, isam2, batch]
