# Vehicle state estimated from SensorData (paper Sec. II estimators block).
# Axes ISO 8855 / REP-103: x forward, y left, z up. SI units.
uint16 VERSION=3
uint8 FL=0
uint8 FR=1
uint8 RL=2
uint8 RR=3
# status
uint8 STATUS_OK=0
uint8 STATUS_DEGRADED=1         # usable, reduced accuracy (low speed, a substituted sensor,
                                # observer converging after a (re)start)
uint8 STATUS_INVALID=2          # do not control on this sample

std_msgs/Header header          # stamp: copied from the SensorData sample it derives from
uint16 version
uint64 step                     # step of the SensorData sample

uint8 status
string status_reason            # empty when STATUS_OK

float64 vx                      # m/s, longitudinal speed of the C.G.
float64 vy                      # m/s, lateral speed of the C.G.
float64 beta                    # rad, side slip angle atan(vy/vx)
float64 beta_dot                # rad/s
float64 yaw_rate                # rad/s, r
float64 yaw_acceleration        # rad/s^2, r_dot
float64 ax                      # m/s^2, used for load transfer
float64 ay                      # m/s^2
float64 steer_angle             # rad, front road-wheel angle delta_f
float64[4] fx                   # N, longitudinal tire force in each wheel's frame
float64 fy_front                # N, front axle lateral force (wheel frames)
float64 fy_rear                 # N, rear axle lateral force
float64[4] fz                   # N, vertical load
float64[4] slip_ratio           # 1, kappa = (R_e w - v_t) / v_t
float64[4] slip_angle           # rad, alpha, positive gives positive (leftward) force

# sensor monitor (esc_estimators/sensor_monitor.py): bit i = signal i of
# steering_wheel_angle, engine_torque, master_cylinder_pressure, ax, ay, yaw_rate,
# wheel_speed[0..3], brake_pressure[0..3]
uint32 sensor_faults            # signals not believed in this sample (substituted or held)
uint32 sensor_faults_latched    # signals latched faulty for the rest of the drive (telltale)
uint32 sensor_faults_cross_check  # of sensor_faults: flagged by a model cross-check, qualified over
                                  # time, so the fault may predate the flag (the identifier rolls back)
uint8 DEGRADED_SENSOR=1         # degraded_causes bits: a channel substituted or held,
uint8 DEGRADED_LOW_SPEED=2      #   v_x below min_speed,
uint8 DEGRADED_CONVERGING=4     #   lateral observer converging after a (re)start,
uint8 DEGRADED_REINITIALISED=8  #   a state re-initialised from its bounds in this step
uint8 degraded_causes
float64 master_cylinder_pressure  # Pa, believed driver brake demand
float64[4] brake_pressure       # Pa, believed wheel pressures
