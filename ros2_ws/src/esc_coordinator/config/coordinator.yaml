# Parameters of the coordinator node and of Coordinator (descriptions and ranges:
# esc_coordinator/coordinator.py, CoordinatorConfig).
coordinator:
  ros__parameters:
    vehicle: d_class_sedan
    input_timeout_s: 0.1          # s wall; run_stack gives 0.5 in lockstep (reproducible runs)
    period: 0.02
    slip_limit: 0.2
    abs_slip_threshold: 0.15
    abs_recovery_rate: 5.0e+6
    # pressure limit, build and release rates: the car's esc.yaml (brakes section)
    min_moment: 50.0
