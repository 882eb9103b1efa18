# D-class sedan, the class of the paper's CarSim vehicle (Choi & Choi 2014, Sec. VII).
# The car's physics as the plant simulates it; no ESC block reads this file. What the
# ESC believes of the car is esc.yaml beside it. SI units. Axes ISO 8855.
#
# Sources:
#   [CS]  Mechanical Simulation CarSim "D-Class Sedan" example data set, values as
#         reported in published ESC/vehicle-dynamics studies that use it
#         (sprung mass 1370 kg, total about 1530 kg, wheelbase 2.78 m, l_f 1.11 m,
#         track 1.55 m, yaw inertia about 2315 kg m^2, roll inertia about 606 kg m^2).
#   [BNP] E. Bakker, L. Nyborg, H. B. Pacejka, "Tyre modelling for use in vehicle
#         dynamics studies", SAE 870421, 1987: Magic Formula coefficient set (Tables).
#   [P]   H. B. Pacejka, Tire and Vehicle Dynamics, 3rd ed., 2012: relaxation
#         lengths (Ch. 7), combined slip by normalised slip (Ch. 4.3).
#   [est] engineering estimate for this class of car, no single source.
schema: plant_physics/1
name: d_class_sedan
body:
  mass: 1530.0               # kg, total [CS]
  sprung_mass: 1370.0        # kg [CS]
  yaw_inertia: 2315.0        # kg m^2 [CS]
  roll_inertia: 606.0        # kg m^2, sprung mass about the roll axis [CS]
  cg_to_front_axle: 1.11     # m, l_f [CS]
  wheelbase: 2.78            # m, l_f + l_r [CS]
  track_front: 1.55          # m [CS]
  track_rear: 1.55           # m [CS]
  cg_height: 0.54            # m [est]
  roll_centre_height_front: 0.05   # m [est]
  roll_centre_height_rear: 0.10    # m [est]
  roll_stiffness_front: 60000.0    # N m/rad, incl. anti-roll bar [est]
  roll_stiffness_rear: 40000.0     # N m/rad [est]
  roll_damping_front: 3500.0       # N m s/rad [est]
  roll_damping_rear: 2500.0        # N m s/rad [est]
  drag_area: 0.66            # m^2, C_d A [est: C_d 0.30, A 2.2 m^2]
  air_density: 1.206         # kg/m^3
  rolling_resistance: 0.012  # 1, f_r [est]
wheels:
  radius: 0.325              # m, effective rolling radius, 215/55 R17 [CS]
  inertia: 0.9               # kg m^2, wheel + brake disc + half shaft [est]
steering:
  ratio: 16.0                # steering-wheel angle / road-wheel angle [est]
brakes:
  gain_front: 3.0e-4         # N m/Pa, wheel brake torque per wheel-cylinder pressure [est]
  gain_rear: 1.5e-4          # N m/Pa [est]
  time_constant: 0.03        # s, hydraulic first-order lag [est]
  build_rate: 1.5e+7          # Pa/s, maximum pressure build rate (150 bar/s) [est]
  release_rate: 1.0e+8        # Pa/s, maximum release rate (1000 bar/s, ABS valve) [est]
  max_pressure: 1.8e+7        # Pa (180 bar) [est]
powertrain:
  driven_axle: front
  overall_ratio: 2.9         # engine / wheel speed in the highest gear [est]
  efficiency: 0.92           # 1 [est]
  max_torque: 320.0          # N m at the crankshaft [est]
  drag_torque: 25.0          # N m, engine braking at zero speed, throttle closed [est]
  drag_torque_per_speed: 0.06  # N m s/rad, added engine braking per crank speed [est]
  idle_speed: 80.0           # rad/s; below it the clutch is open [est]
tire:
  model: magic_formula_1987
  nominal_load: 4000.0       # N, F_z at which the road mu equals the peak force / load
  # [BNP] coefficients; F_z in kN, slip angle in deg, slip ratio in %, forces in N.
  # Lateral: C = a0, D = a1 Fz^2 + a2 Fz, BCD = a3 sin(a4 atan(a5 Fz)), E = a6 Fz^2 + a7 Fz + a8
  lateral: [1.30, -22.1, 1011.0, 1078.0, 1.82, 0.208, 0.000, -0.354, 0.707]
  # Longitudinal: C = b0, D = b1 Fz^2 + b2 Fz, BCD = (b3 Fz^2 + b4 Fz) exp(-b5 Fz), E = b6 Fz^2 + b7 Fz + b8
  longitudinal: [1.65, -21.3, 1144.0, 49.6, 226.0, 0.069, -0.006, 0.056, 0.486]
  relaxation_length_lateral: 0.45       # m [P]
  relaxation_length_longitudinal: 0.20  # m [P]
