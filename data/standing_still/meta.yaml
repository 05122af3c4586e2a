sequence: standing_still
robot: aliengo
legs:
  FL: FL_foot
  FR: FR_foot
  RL: RL_foot
  RR: RR_foot
T_b_imu:
- 0.0
- 0.0
- 0.0
- 0.0
- 0.0
- 1.0
- 0.0
T_b_c:
- 0.33
- 0.0
- 0.05
- 1.0
- 0.0
- 0.0
- 0.0
gravity: 9.81
simulation:
  imu_noise:
    acc_noise_density: 0.0017
    gyro_noise_density: 0.00024
    acc_bias_rw: 0.0
    gyro_bias_rw: 0.0
  sensor_noise:
    q_std_rad: 0.001
    dq_std_rad_s: 0.05
    force_std_N: 5.0
    camera_pos_std_m: 0.005
    camera_rot_std_rad: 0.003490658503988659
