# Peer tuning (issue 15): gtsam_iekf on dev seeds, camera off, 30 settings per recording.
# Swept: the contact (foot-position) sigma, the IMU noise (sensors.imu at 0.3, 1 and 3 times its
# datasheet/assumption defaults) and the foothold random walk (the EKF/IEKF have no robust
# kernel; every IMU sample is a contact event).
# Dev seeds 10-12 (0-49 are dev seeds; 0-2 are the acceptance tests' own), 30 s, three scenarios.
# The filter runs too: the peer takes its contact (and slip) flags. Choose on these, then freeze
# the values in a shipped config; never choose on report seeds.
# Run: muse-graph sweep configs/sweeps/peers_iekf.yaml [--workers 2]
base: ../default.yaml
set:
  estimators: [filter, gtsam_iekf]
  frontend.camera: false
  backend.camera.mode: "off"
grid:
  peers.contact_sigma:
    - [0.005, 0.005, 0.005]
    - [0.01, 0.01, 0.01]
    - [0.02, 0.02, 0.02]
    - [0.03, 0.03, 0.03]
    - [0.05, 0.05, 0.05]
  peers.foothold_process_sigma: [1.0e-4, 1.0e-3]
variants:
  imu:
    - {sensors.imu.acc_noise_density: 0.00051, sensors.imu.gyro_noise_density: 7.2e-05, sensors.imu.acc_bias_rw: 0.0003, sensors.imu.gyro_bias_rw: 3e-05}
    - {sensors.imu.acc_noise_density: 0.0017, sensors.imu.gyro_noise_density: 0.00024, sensors.imu.acc_bias_rw: 0.001, sensors.imu.gyro_bias_rw: 0.0001}
    - {sensors.imu.acc_noise_density: 0.0051, sensors.imu.gyro_noise_density: 0.00072, sensors.imu.acc_bias_rw: 0.003, sensors.imu.gyro_bias_rw: 0.0003}
recordings:
  - simulate: {scenario: flat_trot, duration: 30.0}
    seeds: [10, 11, 12]
  - simulate: {scenario: stairs_crawl, duration: 30.0}
    seeds: [10, 11, 12]
  - simulate: {scenario: rocks_slippery_trot, duration: 30.0}
    seeds: [10, 11, 12]
estimators: [gtsam_iekf]
metrics: [ate_trans_rmse_m, ate_rot_rmse_deg, rpe_trans_rmse_m, vel_rmse_mps]
figure: {x: peers.contact_sigma}
