# D-class sedan, the class of the paper's CarSim vehicle (Choi & Choi 2014, Sec. VII).
# The ESC's calibration of this car: what an ESC supplier is given, and all that the
# ESC cores and nodes read. The car's physics, which the plant simulates, are in
# plant.yaml beside it; the two may differ (model mismatch). SI units. Axes ISO 8855.
#
# Sources:
#   [CS]  Mechanical Simulation CarSim "D-Class Sedan" example data set, values as
#         reported in published ESC/vehicle-dynamics studies that use it
#         (sprung mass 1370 kg, total about 1530 kg, wheelbase 2.78 m, l_f 1.11 m,
#         track 1.55 m, yaw inertia about 2315 kg m^2, roll inertia about 606 kg m^2).
#   [est] engineering estimate for this class of car, no single source.
schema: esc_calibration/1
name: d_class_sedan
body:
  mass: 1530.0               # kg, total [CS]
  sprung_mass: 1370.0        # kg [CS]
  yaw_inertia: 2315.0        # kg m^2 [CS]
  cg_to_front_axle: 1.11     # m, l_f [CS]
  wheelbase: 2.78            # m, l_f + l_r [CS]
  track_front: 1.55          # m [CS]
  track_rear: 1.55           # m [CS]
  cg_height: 0.54            # m [est]
  roll_centre_height_front: 0.05   # m [est]
  roll_centre_height_rear: 0.10    # m [est]
  roll_stiffness_front: 60000.0    # N m/rad, incl. anti-roll bar [est]
  roll_stiffness_rear: 40000.0     # N m/rad [est]
wheels:
  radius: 0.325              # m, effective rolling radius, 215/55 R17 [CS]
  inertia: 0.9               # kg m^2, wheel + brake disc + half shaft [est]
steering:
  ratio: 16.0                # steering-wheel angle / road-wheel angle [est]
brakes:
  gain_front: 3.0e-4         # N m/Pa, wheel brake torque per wheel-cylinder pressure [est]
  gain_rear: 1.5e-4          # N m/Pa [est]
  build_rate: 1.5e+7          # Pa/s, fastest pressure build of the hydraulic unit (150 bar/s) [est]
  release_rate: 1.0e+8        # Pa/s, fastest release (1000 bar/s, ABS valve) [est]
  max_pressure: 1.8e+7        # Pa (180 bar) [est]
  hydraulics: conventional   # the driver's pressure reaches the wheels through the master
                             # cylinder; the unit adds or takes pressure on top of it
                             # (by_wire: the unit makes every wheel's pressure from the
                             # master-cylinder sensor)
powertrain:
  driven_axle: front
  overall_ratio: 2.9         # engine / wheel speed in the highest gear [est]
  efficiency: 0.92           # 1 [est]
sensors:
  # Plausibility limits of the ESC's sensor monitor: full scale of this car's production
  # sensors and the physical bounds of the car (SI). A value outside, or changing faster,
  # is not believed (esc_estimators/sensor_monitor.py).
  steering_wheel_angle_max: 9.5      # rad, steering-wheel lock (1.5 turns) plus margin [est]
  steering_rate_max: 30.0            # rad/s (1700 deg/s; a driver reaches about 1200) [est]
  wheel_speed_max: 256.4           # rad/s (300 km/h at the rolling radius)
  wheel_speed_min: -30.0             # rad/s (reversing at up to about 35 km/h) [est]
  wheel_acceleration_max: 10000.0    # rad/s^2: (K_B p_max + R mu F_z) / I_w at lock-up, with margin
  acceleration_max: 20.0             # m/s^2, accelerometer full scale (about 2 g) [est]
  jerk_max: 400.0                    # m/s^3, accelerometer channels [est]
  yaw_rate_max: 2.6                  # rad/s, gyro full scale (150 deg/s) [est]
  yaw_acceleration_max: 20.0         # rad/s^2 [est]
  pressure_max: 2.5e+7               # Pa, pressure sensor full scale (250 bar) [est]
  pressure_rate_max: 5.0e+8          # Pa/s [est]
  engine_torque_min: -200.0          # N m [est]
  engine_torque_max: 400.0           # N m, above the engine's maximum [est]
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
  cornering_stiffness_front: 110000.0   # N/rad, front axle (two tires) [est]
  cornering_stiffness_rear: 100000.0    # N/rad, rear axle [est]
  longitudinal_stiffness: 120000.0      # N per unit slip ratio, one tire [est]
  relaxation_length: 0.5                # m, sigma of tau_lag = sigma / v_x (eq. 9) [est]
  mu_prior: 1.0                         # road friction assumed before identification
