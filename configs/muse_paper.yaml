# The MUSE paper's front end (issue 17; equations in docs/frontend.md §10): the nonlinear
# observer with a constant gravity reference (f_b = R^T f_n, gait accelerations are noise), the
# camera pseudo-magnetometer, the XKF linearised about the NLO, and the KF with
# z = [leg velocity, camera velocity, camera position], R = diag(R1, R2, R3), whose R1 is
# increased while a stance leg slips, every stance leg kept in the leg average.
# Only the keys where the default differs from the paper are listed; each is a named option.
# Use with any dataset: muse-graph run configs/muse_paper.yaml --set dataset.simulate.scenario=...
dataset:
  simulate:
    scenario: stairs_crawl
    seed: 0
frontend:
  attitude:
    gravity_reference: constant  # default: leg_observer
  slip:
    mode: inflate  # default: drop
    debounce_s: 0.0  # default 0.012 s; here the 2-sample n_debounce (dev seeds 0-4, rocks camera
    # off, slip on / off ATE: 0.11, 0.08, 0.65, 0.06, 0.77 with it, 0.16, 0.16, 1.26, 0.14, 0.84
    # with 0.012 s: R1 inflated a sample later lets a starting slide into the velocity)
  fusion:
    camera_position_drift: 0.0  # R3 white, as in the paper; default 0.01 m/m (consider state)
    camera_climb_drift: 0.0  # default 0.05 m/m
    leg_drift_std: 0.0  # default 0.005: the legs' slow error as position process noise
    tilt_offset_std: 0.0  # default 0.01 rad: the attitude error in the reported covariance
    yaw_drift_density: 0.0  # default 0.006 rad/√s
estimators: [camera, filter]
