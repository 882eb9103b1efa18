# The release campaign: the ESC over its operating envelope, 5952 runs (1984 design points
# and directions x 3 variants), 1427 s on 2 local workers here (README, "Campaigns").
#   scripts/campaign release --report
# Factors drawn as scrambled Sobol' points per family (seeded); every point runs with each
# variant on identical inputs, each manoeuvre in both directions where it has a mirror.
# Plant-side mass / yaw inertia / C.G. vary while the ESC keeps the nominal esc.yaml
# (model mismatch); c_prior and mu_prior change what the ESC's calibration believes.
schema: esc_campaign/1
name: release
description: every shipped manoeuvre family over road, speed, car, load, tire and sensor tolerances
seed: 20261217
design: {kind: sobol, samples: 128}
variants: [proposed, conventional, rule_based]
criteria:
  peak_abs_beta_deg: 10.0
  fmvss: true
classify_failures: true
factors:
  mu: {range: [0.2, 1.0]}
  speed_kmh: {range: [40.0, 120.0]}
  vehicle: {values: [d_class_sedan, mid_size_suv]}
  mass: {range: [0.8, 1.2]}
  yaw_inertia: {range: [0.8, 1.2]}
  cg: {range: [0.9, 1.1]}
  c_prior: {range: [0.7, 1.4]}
  mu_prior: {range: [0.5, 1.2]}
  noise: {values: [ideal, production_plus, production_minus]}
  noise_seed: {values: [1, 2, 3, 4]}
families:
  - scenario: paper_high_mu_turn_brake
    directions: [left, right]
  - scenario: paper_low_mu_slalom_brake
    directions: [left, right]
  # the regulation's test: 80 km/h on a high-friction surface, A from the slowly
  # increasing steer of each plant variant, amplitudes 1.5A-6.5A
  - name: fmvss126_sine_with_dwell
    scenario: fmvss126_sine_with_dwell
    directions: [left, right]
    factors: {amplitude_A: {range: [1.5, 6.5]}, mu: null, speed_kmh: null}
  # the same manoeuvre off the regulation's speed and surface (labelled fmvss126-style)
  - name: sine_with_dwell_style
    scenario: fmvss126_sine_with_dwell
    directions: [left, right]
    factors: {amplitude_A: {range: [1.5, 6.5]}}
  - scenario: split_mu_straight_brake
    directions: [left, right]
    factors:
      mu: null
      split_mu: {values: [[0.85, 0.3], [1.0, 0.2], [0.7, 0.4], [0.9, 0.5]]}
  - scenario: mu_step_turn
    directions: [left, right]
    factors: {mu_after: {range: [0.2, 0.6]}}
  - scenario: moderate_lane_change
    directions: [left, right]
    normal_driving: true
  - scenario: iso3888_2_double_lane_change
    directions: [left]
  - scenario: steady_state_circle
    directions: [left, right]
    normal_driving: true
    samples: 32
