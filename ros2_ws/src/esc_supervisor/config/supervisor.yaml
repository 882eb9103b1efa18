# Parameters of the supervisor node and of Supervisor (descriptions and ranges:
# esc_supervisor/supervisor.py, SupervisorConfig). Table I of the paper: N = 8,
# t_s = 0.02 s, t_p = 0.03 s, R = 1, Q = P = diag(1, 0, 7, 0) x 10^weight_exponent.
supervisor:
  ros__parameters:
    vehicle: d_class_sedan
    input_timeout_s: 0.1          # s wall; run_stack gives 0.5 in lockstep (reproducible runs)
    variant: proposed
    period: 0.02
    horizon: 8
    prediction_step: 0.03
    weight_exponent: 8.0
    q_beta: 1.0
    q_yaw_rate: 7.0
    r_weight: 1.0
    min_tau: 0.005
    saturation_threshold: 0.9
    activation_utilisation: 0.9
    deactivation_utilisation: 0.8
    yaw_error_on: 0.1
    yaw_error_off: 0.05
    beta_error_on: 0.05
    beta_error_off: 0.03
    hold_time: 0.3
    linearisation: axle           # one lumped axle curve; per_tire (the paper's) costs +10 % integral |M_z| on high mu (README)
    gate: output                  # act on the controller's own |u_0| (errors: the former
                                  # hysteresis on the thresholds above; none: the paper)
    gate_on: 0.2                  # rad/s^2 of |u_0| / I_z: 463 N m on the sedan, 704 N m on
                                  # the SUV; the SUV's MPC asks 530 N m at 0.49 g in slowly
                                  # increasing steer, where no ESC may act
    gate_off: 0.1
    rate_limited: true            # one-step Delta M_z within the calibration's hydraulics
    min_speed: 5.0
    rule_yaw_gain: 15000.0
    rule_beta_gain: 60000.0
    rule_beta_threshold: 0.06
