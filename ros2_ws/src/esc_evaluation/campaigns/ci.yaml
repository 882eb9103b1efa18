# The campaign CI runs (about 20 runs, under a minute on 2 workers): every kind of factor
# and family once, small enough to run on every change. scripts/campaign ci
schema: esc_campaign/1
name: ci
description: a representative subset of release.yaml for CI
seed: 2026
design: {kind: sobol, samples: 2}
variants: [proposed, rule_based]
criteria:
  peak_abs_beta_deg: 10.0
factors:
  mu: {range: [0.2, 1.0]}
  speed_kmh: {range: [50.0, 110.0]}
  mass: {range: [0.8, 1.2]}
  noise: {values: [ideal, production_plus]}
families:
  - scenario: paper_low_mu_slalom_brake
    directions: [left, right]
  - scenario: fmvss126_sine_with_dwell
    factors: {amplitude_A: {values: [3.0, 6.5]}, mu: null, speed_kmh: null}
  - scenario: split_mu_straight_brake
    factors: {split_mu: {values: [[0.85, 0.3], [1.0, 0.2]]}, mu: null}
  - scenario: moderate_lane_change
    normal_driving: true
