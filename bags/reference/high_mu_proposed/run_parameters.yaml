scenario: paper_high_mu_turn_brake
scenario_overrides: {}
vehicle: d_class_sedan
plant_vehicle: d_class_sedan
variant: proposed
mode: lockstep
time_scale: 1.0
ros_domain_id: 42
run_id: 0
started_by: process start
git_commit: e46b692f900f01b9af097e8e571b9ec7ebc34637
git_describe: e46b692
nodes:
  recorder:
    output: /tmp/tmp.YJ9AeDtCv3/high_mu_proposed
    strict_parameters: true
  estimator:
    use_sim_time: true
    wait_for_readers: true
    strict_parameters: true
    extra_readers: 0
    vehicle: d_class_sedan
    input_timeout_s: 0.5
  tire_identifier:
    use_sim_time: true
    wait_for_readers: true
    strict_parameters: true
    extra_readers: 0
    vehicle: d_class_sedan
    input_timeout_s: 0.5
  supervisor:
    use_sim_time: true
    wait_for_readers: true
    strict_parameters: true
    extra_readers: 0
    vehicle: d_class_sedan
    input_timeout_s: 0.5
    variant: proposed
  coordinator:
    use_sim_time: true
    wait_for_readers: true
    strict_parameters: true
    extra_readers: 0
    vehicle: d_class_sedan
    input_timeout_s: 0.5
  plant_sim:
    scenario: paper_high_mu_turn_brake
    vehicle: d_class_sedan
    mode: lockstep
    time_scale: 1.0
    scenario_overrides: ''
    wait_for_controller: true
    summary_path: /tmp/run_stack_2z35htdd/plant_summary_0.json
    keep_alive: true
    reset_nodes:
    - estimator
    - tire_identifier
    - supervisor
    - coordinator
    - recorder
    wait_for_subscribers: 3
    strict_parameters: true
    extra_readers: 0
plant_summary:
  run_id: 0
  scenario: paper_high_mu_turn_brake
  vehicle: d_class_sedan
  mode: lockstep
  faults: none
  first_step_unix_s: 1798212878.4454942
  steps: 401
  sim_time_s: 8.0
  wall_time_s: 2.0331965839995974
  real_time_factor: 3.934690852304513
  published:
    /clock: 401
    esc/sensors: 401
    esc/plant/truth: 401
    esc/plant/pose: 401
    /diagnostics: 10
  unacknowledged_topics: []
  end_of_run_ack_wait_s: 0.10570485900097992
  lockstep_timeouts: 0
  deadline_misses: 0
  stale_fallbacks: 0
  realtime_overruns: 0
  rejected_commands: 0
  safe_state_steps: 0
  invalid_brake_targets: 0
  sample_publish_ms_mean: 1.533443693307773
