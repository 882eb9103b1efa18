# Parameters of the plant_sim node (ros2 run esc_plant_sim plant_sim --ros-args
# --params-file <share>/esc_plant_sim/config/plant_sim.yaml). Descriptions and ranges
# are declared in the node (ros2 param describe).
plant_sim:
  ros__parameters:
    scenario: paper_high_mu_turn_brake
    scenario_overrides: ''
    vehicle: ''
    mode: lockstep
    time_scale: 1.0
    integration_rate_hz: 1000.0
    command_timeout_s: 1.0
    command_max_age_steps: 5
    wait_for_subscribers: 1
    extra_readers: 0
    wait_for_recorder: true
    wait_for_controller: true
    discovery_timeout_s: 20.0
    noise_seed: 0
    noise_profile: ''             # production_plus / production_minus: the sensor set the
                                  # ESC is designed for (gyro, accelerometers, 0.1 deg steering
                                  # steps, 48-tooth wheel encoders, offsets > 0 / < 0); '' = the lists
    # order: steering_wheel_angle, wheel_speed, engine_torque, master_cylinder_pressure,
    #        brake_pressure, ax, ay, yaw_rate (SI units)
    noise_std: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    noise_bias: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    noise_resolution: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    encoder_teeth: 0              # wheel speeds from tooth edges (0: the true speed)
    summary_path: ''
    timing_log: ''
    # fault injection, added to the scenario's faults: (esc_plant_sim/faults.py), e.g.
    # '[{channel: yaw_rate, kind: spike, magnitude: 1.0e+6, start_s: 1.0, end_s: 1.2}]'
    faults: ''
