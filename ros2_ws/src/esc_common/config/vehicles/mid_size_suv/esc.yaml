# Mid-size SUV: a second car for the stack, to show that a vehicle is data and
# that nothing in the ESC is fitted to the sedan. Heavier, higher C.G., longer
# wheelbase, rear-wheel drive. Same layout as d_class_sedan/.
# The ESC's calibration of this car: what an ESC supplier is given, and all that the
# ESC cores and nodes read. The car's physics, which the plant simulates, are in
# plant.yaml beside it; the two may differ (model mismatch). SI units. Axes ISO 8855.
#
# Sources:
#   [est] engineering estimate for a 2 t mid-size SUV, no single source: mass and
#         geometry in the range of the class's published specifications; yaw inertia
#         from a radius of gyration of 0.46 x wheelbase; brake gains scaled with mass
#         and wheel radius from the sedan.
schema: esc_calibration/1
name: mid_size_suv
body:
  mass: 2050.0               # kg, total [est]
  sprung_mass: 1830.0        # kg [est]
  yaw_inertia: 3520.0        # kg m^2 [est]
  cg_to_front_axle: 1.33     # m, l_f (53 % of the weight on the front axle) [est]
  wheelbase: 2.85            # m, l_f + l_r [est]
  track_front: 1.62          # m [est]
  track_rear: 1.63           # m [est]
  cg_height: 0.68            # m [est]
  roll_centre_height_front: 0.08   # m [est]
  roll_centre_height_rear: 0.15    # m [est]
  roll_stiffness_front: 95000.0    # N m/rad, incl. anti-roll bar [est]
  roll_stiffness_rear: 65000.0     # N m/rad [est]
wheels:
  radius: 0.36               # m, effective rolling radius, 255/55 R19 [est]
  inertia: 1.5               # kg m^2, wheel + brake disc + half shaft [est]
steering:
  ratio: 17.0                # steering-wheel angle / road-wheel angle [est]
brakes:
  gain_front: 4.5e-4         # N m/Pa, wheel brake torque per wheel-cylinder pressure [est]
  gain_rear: 2.2e-4          # N m/Pa [est]
  build_rate: 1.5e+7          # Pa/s, fastest pressure build of the hydraulic unit (150 bar/s) [est]
  release_rate: 1.0e+8        # Pa/s, fastest release (1000 bar/s, ABS valve) [est]
  max_pressure: 1.8e+7        # Pa (180 bar) [est]
  hydraulics: conventional   # the driver's pressure reaches the wheels through the master
                             # cylinder; the unit adds or takes pressure on top of it
                             # (by_wire: the unit makes every wheel's pressure from the
                             # master-cylinder sensor)
powertrain:
  driven_axle: rear
  overall_ratio: 2.7         # engine / wheel speed in the highest gear [est]
  efficiency: 0.92           # 1 [est]
sensors:
  # Plausibility limits of the ESC's sensor monitor: full scale of this car's production
  # sensors and the physical bounds of the car (SI). A value outside, or changing faster,
  # is not believed (esc_estimators/sensor_monitor.py).
  steering_wheel_angle_max: 9.5      # rad, steering-wheel lock (1.5 turns) plus margin [est]
  steering_rate_max: 30.0            # rad/s (1700 deg/s; a driver reaches about 1200) [est]
  wheel_speed_max: 231.5           # rad/s (300 km/h at the rolling radius)
  wheel_speed_min: -30.0             # rad/s (reversing at up to about 35 km/h) [est]
  wheel_acceleration_max: 10000.0    # rad/s^2: (K_B p_max + R mu F_z) / I_w at lock-up, with margin
  acceleration_max: 20.0             # m/s^2, accelerometer full scale (about 2 g) [est]
  jerk_max: 400.0                    # m/s^3, accelerometer channels [est]
  yaw_rate_max: 2.6                  # rad/s, gyro full scale (150 deg/s) [est]
  yaw_acceleration_max: 20.0         # rad/s^2 [est]
  pressure_max: 2.5e+7               # Pa, pressure sensor full scale (250 bar) [est]
  pressure_rate_max: 5.0e+8          # Pa/s [est]
  engine_torque_min: -200.0          # N m [est]
  engine_torque_max: 550.0           # N m, above the engine's maximum [est]
sensor_noise:
  # What the ESC's filters and thresholds are designed for: production sensors' noise
  # (1 sigma) and the largest zero-point offsets they may have (SI).
  yaw_rate_std: 0.0052               # rad/s (0.3 deg/s), MEMS gyro [est]
  yaw_rate_offset: 0.0087            # rad/s (0.5 deg/s) [est]
  acceleration_std: 0.05             # m/s^2 [est]
  acceleration_offset: 0.1           # m/s^2 [est]
  steering_resolution: 0.0017        # rad (0.1 deg) steering-wheel angle sensor step [est]
  steering_offset: 0.035             # rad (2 deg) steering-wheel angle offset [est]
tire_priors:
  # What the ESC calibration knows about the car: priors of the tire identifier and the
  # reference model's linear car. Round calibration values, not the plant's tire data.
  cornering_stiffness_front: 120000.0   # N/rad, front axle (two tires) [est]
  cornering_stiffness_rear: 110000.0    # N/rad, rear axle [est]
  longitudinal_stiffness: 140000.0      # N per unit slip ratio, one tire [est]
  relaxation_length: 0.5                # m, sigma of tau_lag = sigma / v_x (eq. 9) [est]
  mu_prior: 1.0                         # road friction assumed before identification
