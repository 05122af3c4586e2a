# Ablation: rocks_slippery without the camera and with every slip mechanism off, so slipping
# feet stay in the leg-odometry average. Compare with rocks_slippery_no_camera.yaml.
# Off: the front end's slip detection (and with it the friction-cone check and the R1 slip
# inflation) and the back end's Cauchy kernel on leg factors.
# Still on (not slip mechanisms, but they soften a slip): the back end's per-keyframe R1 rescale
# from the spread of the transported leg samples (backend.leg.r1: scatter) and the front end's
# per-leg velocity floor (frontend.leg_odometry.velocity_std_floor).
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
  leg:
    kernel: none
estimators: [filter, isam2, batch]
