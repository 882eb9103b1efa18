# Parameters of the tire_identifier node and of TireIdentifier (descriptions and ranges:
# esc_estimators/tire_identifier.py, IdentifierConfig). Priors: tire_priors of the car's esc.yaml.
tire_identifier:
  ros__parameters:
    vehicle: d_class_sedan
    input_timeout_s: 0.1          # s wall; run_stack gives 0.5 in lockstep (reproducible runs)
    period: 0.02
    initial_covariance: 1.0
    process_noise: 1.0e-4
    measurement_noise: 1.0e-4
    min_slip_angle: 0.01
    linear_ratio: 0.85
    bent_ratio: 0.7
    min_speed: 10.0
    stiffness_bounds: [0.3, 3.0]
    mu_bounds: [0.1, 1.3]
