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
git_commit: 9a0ca6ad1cbe56ef6b4de4e7189d752d78200e7b
git_describe: 9a0ca6a
nodes:
  recorder:
    output: /tmp/tmp.RQGrbtEFRA/high_mu_proposed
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
    summary_path: /tmp/run_stack_2hf07wgm/plant_summary_0.json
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
  first_step_unix_s: 1797560164.7245286
  steps: 401
  sim_time_s: 8.0
  wall_time_s: 2.600236665995908
  real_time_factor: 3.0766430243133067
  published:
    /clock: 401
    esc/sensors: 401
    esc/plant/truth: 401
    esc/plant/pose: 401
    /diagnostics: 9
  unacknowledged_topics: []
  end_of_run_ack_wait_s: 0.10652548300276976
  lockstep_timeouts: 0
  deadline_misses: 0
  stale_fallbacks: 0
  realtime_overruns: 0
  rejected_commands: 0
  safe_state_steps: 0
  invalid_brake_targets: 0
  sample_publish_ms_mean: 2.3769904413952045
