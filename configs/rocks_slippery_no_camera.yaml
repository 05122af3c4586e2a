# Ablation: rocks_slippery without the camera. Proprioceptive only (IMU + legs), so yaw is
# gyro-only; slip detection stays on. The smoother gets no camera factors either.
dataset:
  simulate:
    scenario: rocks_slippery_trot
    seed: 0
frontend:
  camera: false
  slip:
    enabled: true
backend:
  camera:
    mode: "off"
estimators: [filter, isam2, batch]
