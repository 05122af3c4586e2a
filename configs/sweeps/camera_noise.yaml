# How much camera noise before the legs matter most: the simulated camera's white pose noise
# scaled by 1, 3, 10 and 30 (5 mm / 0.2° per sample at 1x), with the estimators told the same
# noise (pseudo-magnetometer variance and the smoother's camera sigmas scale along), against
# the proprioceptive-only filter and smoother (camera off), which do not depend on it.
# Run: muse-graph sweep configs/sweeps/camera_noise.yaml [--workers 2]
base: ../default.yaml
set:
  estimators: [camera, filter, isam2]
variants:
  noise:
    - dataset.simulate.options.camera_position_noise: 0.005
      dataset.simulate.options.camera_rotation_noise: 0.00349
      frontend.attitude.r_mag_camera: 1.0e-4
      sensors.camera.position_std: 0.005
      sensors.camera.rotation_std: 0.005
    - dataset.simulate.options.camera_position_noise: 0.015
      dataset.simulate.options.camera_rotation_noise: 0.01047
      frontend.attitude.r_mag_camera: 9.0e-4
      sensors.camera.position_std: 0.015
      sensors.camera.rotation_std: 0.015
    - dataset.simulate.options.camera_position_noise: 0.05
      dataset.simulate.options.camera_rotation_noise: 0.0349
      frontend.attitude.r_mag_camera: 1.0e-2
      sensors.camera.position_std: 0.05
      sensors.camera.rotation_std: 0.05
    - dataset.simulate.options.camera_position_noise: 0.15
      dataset.simulate.options.camera_rotation_noise: 0.1047
      frontend.attitude.r_mag_camera: 9.0e-2
      sensors.camera.position_std: 0.15
      sensors.camera.rotation_std: 0.15
  camera:
    - {frontend.camera: true}
    - {frontend.camera: false, backend.camera.mode: "off", estimators: [filter, isam2]}
recordings:
  - simulate: {scenario: flat_trot, duration: 20.0}
    seeds: [0, 1]
metrics: [ate_trans_rmse_m, ate_rot_rmse_deg, rpe_trans_rmse_m, vel_rmse_mps]
figure: {x: dataset.simulate.options.camera_position_noise, log_x: true}
