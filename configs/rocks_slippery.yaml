# Trot over rocks with slippery patches (the paper's Fig. 2, right), camera on, slip
# detection on (DESIGN reference values written out because this is the ablation's baseline).
dataset:
  simulate:
    scenario: rocks_slippery_trot
    seed: 0
frontend:
  camera: true
  slip:
    enabled: true
    v_slip: 0.15
    n_debounce: 3
    slip_covariance_gain: 1000.0
estimators: [camera, filter, isam2, batch]
