# Mid-size SUV: a second car for the stack, to show that a vehicle is data and
# that nothing in the ESC is fitted to the sedan. Heavier, higher C.G., longer
# wheelbase, rear-wheel drive. Same layout as d_class_sedan/.
# The car's physics as the plant simulates it; no ESC block reads this file. What the
# ESC believes of the car is esc.yaml beside it. SI units. Axes ISO 8855.
#
# Sources:
#   [BNP] E. Bakker, L. Nyborg, H. B. Pacejka, "Tyre modelling for use in vehicle
#         dynamics studies", SAE 870421, 1987: Magic Formula coefficient set (the
#         sedan's set; the heavier loads exercise its load sensitivity).
#   [P]   H. B. Pacejka, Tire and Vehicle Dynamics, 3rd ed., 2012: relaxation lengths.
#   [est] engineering estimate for a 2 t mid-size SUV, no single source: mass and
#         geometry in the range of the class's published specifications; yaw inertia
#         from a radius of gyration of 0.46 x wheelbase; brake gains scaled with mass
#         and wheel radius from the sedan.
schema: plant_physics/1
name: mid_size_suv
body:
  mass: 2050.0               # kg, total [est]
  sprung_mass: 1830.0        # kg [est]
  yaw_inertia: 3520.0        # kg m^2 [est]
  roll_inertia: 950.0        # kg m^2, sprung mass about the roll axis [est]
  cg_to_front_axle: 1.33     # m, l_f (53 % of the weight on the front axle) [est]
  wheelbase: 2.85            # m, l_f + l_r [est]
  track_front: 1.62          # m [est]
  track_rear: 1.63           # m [est]
  cg_height: 0.68            # m [est]
  roll_centre_height_front: 0.08   # m [est]
  roll_centre_height_rear: 0.15    # m [est]
  roll_stiffness_front: 95000.0    # N m/rad, incl. anti-roll bar [est]
  roll_stiffness_rear: 65000.0     # N m/rad [est]
  roll_damping_front: 5500.0       # N m s/rad [est]
  roll_damping_rear: 4000.0        # N m s/rad [est]
  drag_area: 1.01            # m^2, C_d A [est: C_d 0.36, A 2.8 m^2]
  air_density: 1.206         # kg/m^3
  rolling_resistance: 0.013  # 1, f_r [est]
wheels:
  radius: 0.36               # m, effective rolling radius, 255/55 R19 [est]
  inertia: 1.5               # kg m^2, wheel + brake disc + half shaft [est]
steering:
  ratio: 17.0                # steering-wheel angle / road-wheel angle [est]
brakes:
  gain_front: 4.5e-4         # N m/Pa, wheel brake torque per wheel-cylinder pressure [est]
  gain_rear: 2.2e-4          # N m/Pa [est]
  time_constant: 0.03        # s, hydraulic first-order lag [est]
  build_rate: 1.5e+7          # Pa/s, maximum pressure build rate (150 bar/s) [est]
  release_rate: 1.0e+8        # Pa/s, maximum release rate (1000 bar/s, ABS valve) [est]
  max_pressure: 1.8e+7        # Pa (180 bar) [est]
powertrain:
  driven_axle: rear
  overall_ratio: 2.7         # engine / wheel speed in the highest gear [est]
  efficiency: 0.92           # 1 [est]
  max_torque: 450.0          # N m at the crankshaft [est]
  drag_torque: 35.0          # N m, engine braking at zero speed, throttle closed [est]
  drag_torque_per_speed: 0.06  # N m s/rad, added engine braking per crank speed [est]
  idle_speed: 80.0           # rad/s; below it the clutch is open [est]
tire:
  model: magic_formula_1987
  nominal_load: 5000.0       # N, F_z at which the road mu equals the peak force / load
  # [BNP] coefficients; F_z in kN, slip angle in deg, slip ratio in %, forces in N.
  # Lateral: C = a0, D = a1 Fz^2 + a2 Fz, BCD = a3 sin(a4 atan(a5 Fz)), E = a6 Fz^2 + a7 Fz + a8
  lateral: [1.30, -22.1, 1011.0, 1078.0, 1.82, 0.208, 0.000, -0.354, 0.707]
  # Longitudinal: C = b0, D = b1 Fz^2 + b2 Fz, BCD = (b3 Fz^2 + b4 Fz) exp(-b5 Fz), E = b6 Fz^2 + b7 Fz + b8
  longitudinal: [1.65, -21.3, 1144.0, 49.6, 226.0, 0.069, -0.006, 0.056, 0.486]
  relaxation_length_lateral: 0.45       # m [P]
  relaxation_length_longitudinal: 0.20  # m [P]
