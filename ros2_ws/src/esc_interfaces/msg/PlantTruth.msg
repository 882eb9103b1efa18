# Ground truth of the vehicle plant simulator at the instant of the SensorData sample.
# Axes ISO 8855 / REP-103: x forward, y left, z up; global frame "map" for the pose.
uint16 VERSION=2
uint8 FL=0
uint8 FR=1
uint8 RL=2
uint8 RR=3

std_msgs/Header header          # stamp: same as the SensorData sample of this step
uint16 version
uint64 step

float64 vx                      # m/s, C.G. velocity in the body frame
float64 vy                      # m/s
float64 beta                    # rad, atan2(vy, vx)
float64 yaw_rate                # rad/s
float64 yaw_acceleration        # rad/s^2
float64 ax                      # m/s^2, C.G. acceleration in the body frame (no gravity)
float64 ay                      # m/s^2
float64 roll                    # rad, positive: right side down
float64 roll_rate               # rad/s
float64 steering_wheel_angle    # rad
float64 steer_angle             # rad, front road-wheel angle delta_f
float64[4] wheel_speed          # rad/s
float64[4] fx                   # N, longitudinal tire force, wheel frame
float64[4] fy                   # N, lateral tire force, wheel frame
float64[4] fz                   # N, vertical load
float64[4] slip_ratio           # 1, steady-state slip ratio
float64[4] slip_angle           # rad, steady-state slip angle
float64[4] mu                   # 1, road friction under each wheel
float64[2] cornering_stiffness  # N/rad, front and rear axle: the tires' zero-slip slopes at their
                                # current loads (the truth of TireParameters' c_front, c_rear)
float64[4] brake_pressure       # Pa, wheel-cylinder pressure
float64 mz_tires                # N m, yaw moment of all tire forces about the C.G.
float64 engine_torque           # N m
float64 master_cylinder_pressure  # Pa
float64 x                       # m, global position of the C.G.
float64 y                       # m
float64 yaw                     # rad, heading psi
float64 lateral_displacement    # m, C.G. displacement normal to the initial heading
float64 distance                # m, path length travelled
