# Parameters of the tire_identifier node and of TireIdentifier (descriptions and ranges:
# esc_estimators/tire_identifier.py, IdentifierConfig). Priors: tire_priors of the car's esc.yaml.
tire_identifier:
  ros__parameters:
    vehicle: d_class_sedan
    input_timeout_s: 0.1          # s wall; run_stack gives 0.5 in lockstep (reproducible runs)
    period: 0.02
    filter_cutoff_hz: 3.0         # as the estimator's derivative_cutoff_hz (sizes the state's force noise)
    regression_cutoff_hz: 2.0     # r' of (I2): 0.06 rad/s^2 of gyro noise (0.23 at 10 Hz)
    # cornering stiffness from lag(delta - L r / v_x) (no v_y needed)
    stiffness_variance: 0.25      # C_prior / C known to +-0.5 (1 sigma) before any data
    offset_variance: 1.0e-5       # rad^2: +-0.003 rad of delta - L r / v_x offset (sensor offsets)
    stiffness_process_noise: 1.0e-6
    offset_process_noise: 1.0e-9
    slip_noise: 1.0e-6            # rad^2: 0.001 rad 1 sigma of model error (the sensors' own
                                  # noise is added from the calibration's sensor_noise)
    min_information: 0.01         # a sample must explain 1 % of R to teach
    noise_significance: 3.0       # a bent sample falls short of the linear tire by 3 sigma of force noise

    linear_utilisation: 0.5       # both axles below half their available force
    bent_share: 0.05              # of the 2 Hz filter's memory (6 steps after one bent sample)
    linear_ratio: 0.85            # and neither looking bent in the state's slip angles
    # friction from bent or sliding samples, floored by what the forces prove
    initial_covariance: 1.0
    process_noise: 1.0e-4
    measurement_noise: 1.0e-4
    min_slip_angle: 0.01
    bent_ratio: 0.7
    floor_steps: 3
    floor_fraction: 0.9           # mu >= 0.9 x what the forces proved (force and load errors)
    floor_memory_s: 0.4           # what the forces proved stays proven for 0.4 s
    limit_shortfall: 1.3          # the linear car asks 30 % more a_y than the car makes: at its limit
    limit_steady_s: 0.3
    ceiling_fraction: 0.95
    rollback_s: 0.6               # longer than the sensor monitor's slowest detection here (0.52 s)
    snapshot_period: 0.1
    min_speed: 10.0
    stiffness_bounds: [0.3, 3.0]
    mu_bounds: [0.1, 1.3]
