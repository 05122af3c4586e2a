# Ablation: rocks_slippery without the camera and without slip detection, so slipping feet
# stay in the leg-odometry average. Compare with rocks_slippery_no_camera.yaml.
dataset:
  simulate:
    scenario: rocks_slippery_trot
    seed: 0
frontend:
  camera: false
  slip:
    enabled: false
backend:
  camera:
    mode: "off"
estimators: [filter, isam2, batch]
