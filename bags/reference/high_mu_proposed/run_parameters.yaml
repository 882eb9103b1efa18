scenario: paper_high_mu_turn_brake
scenario_overrides: {}
vehicle: d_class_sedan
plant_vehicle: d_class_sedan
variant: proposed
mode: lockstep
time_scale: 1.0
ros_domain_id: 42
git_commit: 08a2d75675301d537dc43501666c6168ae299fbf
git_describe: 08a2d75
nodes:
  recorder:
    output: /tmp/tmp.CHhOHn1Hex/high_mu_proposed
    strict_parameters: true
  estimator:
    use_sim_time: true
    strict_parameters: true
    vehicle: d_class_sedan
    input_timeout_s: 0.5
  tire_identifier:
    use_sim_time: true
    strict_parameters: true
    vehicle: d_class_sedan
    input_timeout_s: 0.5
  supervisor:
    use_sim_time: true
    strict_parameters: true
    vehicle: d_class_sedan
    input_timeout_s: 0.5
    variant: proposed
  coordinator:
    use_sim_time: true
    strict_parameters: true
    vehicle: d_class_sedan
    input_timeout_s: 0.5
  plant_sim:
    scenario: paper_high_mu_turn_brake
    vehicle: d_class_sedan
    mode: lockstep
    time_scale: 1.0
    scenario_overrides: ''
    wait_for_controller: true
    summary_path: /tmp/run_stack_tny3y9a2/plant_summary.json
    wait_for_subscribers: 3
    strict_parameters: true
exit_codes:
  estimator: 0
  tire_identifier: 0
  supervisor: 0
  coordinator: 0
  recorder: 0
  plant_sim: 0
plant_summary:
  scenario: paper_high_mu_turn_brake
  vehicle: d_class_sedan
  mode: lockstep
  faults: none
  steps: 401
  sim_time_s: 8.0
  wall_time_s: 2.0768011069994827
  real_time_factor: 3.852078069988236
  published:
    /clock: 401
    esc/sensors: 401
    esc/plant/truth: 401
    /diagnostics: 10
  unacknowledged_topics: []
  lockstep_timeouts: 0
  deadline_misses: 0
  stale_fallbacks: 0
  realtime_overruns: 0
  rejected_commands: 0
  safe_state_steps: 0
  invalid_brake_targets: 0
  sample_publish_ms_mean: 1.0451725760177304
