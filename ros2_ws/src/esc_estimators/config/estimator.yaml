# Parameters of the estimator node and of VehicleStateEstimator (descriptions and
# ranges: esc_estimators/state_estimator.py, EstimatorConfig).
estimator:
  ros__parameters:
    vehicle: d_class_sedan
    input_timeout_s: 0.1          # s wall; run_stack gives 0.5 in lockstep (reproducible runs)
    period: 0.02
    derivative_cutoff_hz: 3.0     # r' noise 0.09 rad/s^2 from the 0.3 deg/s gyro (0.23 at 10 Hz)
    speed_gain_free: 5.0
    speed_gain_braked: 2.0
    free_wheel_pressure: 200000.0
    free_wheel_slip: 0.03
    free_wheel_acceleration: 15.0  # m/s^2: beyond what the road lets a car do (1.5 g)
    free_wheel_drive_slip: 0.00118  # 46 N m per driven wheel on the sedan (the former 100 N m at engine x ratio)
    lateral_gain: 5.0
    linear_utilisation: 0.5
    saturated_utilisation: 0.85
    min_speed: 2.0
    offset_time_constant_s: 0.5   # gyro offset against the free axle's wheel yaw rate, a_y, a_x
                                  # (against the free wheels' R w') and steering offsets, in
                                  # straight driving (sensor_offsets.py)
    offset_settle_s: 0.2
    convergence_s: 0.5            # s of trusted observer before OK: lateral_gain x 0.5 s = 2.5 time
                                  # constants, a 10 deg start error decays below 1 deg
    convergence_slip: 0.0087      # rad (0.5 deg): observer and estimate agree while it converges
    # sensor monitor (esc_estimators/sensor_monitor.py, MonitorConfig)
    qualification_s: 0.1          # a cross-check fails 5 samples in a row before it flags
    dequalification_s: 0.3        # plausible for 15 samples before a channel is believed again
    latch_count: 3                # the third fault of a channel in a drive latches it
    hold_max_s: 1.0               # longest hold of a channel without a substitute
    yaw_rate_tolerance: 0.1       # rad/s
    yaw_rate_tolerance_rel: 0.2
    lateral_tolerance: 2.0        # m/s^2
    steady_yaw_acceleration: 0.3  # rad/s^2 (1.0 read a slide being caught, beta decaying, as an a_y fault)
    wheel_tolerance: 0.25
    longitudinal_tolerance: 2.5   # m/s^2
    force_tolerance: 1.0          # m/s^2 (the balance leaves out drag: 0.2-0.4 m/s^2 measured)
    force_tolerance_rel: 0.15     # brake-gain and mass errors scale with the braking
