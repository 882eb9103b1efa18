# Identification drive: a steering sweep 0.2 -> 0.8 Hz at 80 km/h on a dry road, 15 deg
# at the steering wheel (lateral acceleration about +-2 m/s^2: near-linear tires, no ESC
# intervention expected). The rising frequency varies the front / rear force ratio (the
# yaw response lags the steering more as the frequency rises), which separates C_f from
# C_r; ISO 7401-style random / sweep steering input.
name: identification_sweep
description: steering sweep 0.2-0.8 Hz, 15 deg at the wheel, 80 km/h, mu 0.85, speed held
vehicle: d_class_sedan
duration: 14.0
initial_speed_kmh: 80.0
road:
  mu: 0.85
driver:
  speed:
    mode: hold
  steering:
    type: sweep
    amplitude_deg: 15.0
    frequency_start_hz: 0.2
    frequency_end_hz: 0.8
    start_s: 1.0
    duration_s: 12.0
