# Axle tire parameters identified online (paper Sec. II, brush model eq. 14-17), with what
# the identifier knows of each (esc_estimators/tire_identifier.py).
uint16 VERSION=2

std_msgs/Header header          # stamp: of the VehicleState sample last used
uint16 version
uint64 step

float64 c_front                 # N/rad, front axle cornering stiffness C_f
float64 c_rear                  # N/rad, rear axle cornering stiffness C_r
float64 mu                      # 1, road friction coefficient
float64 confidence              # 0..1, 0 = prior only, 1 = well excited and converged
bool excited                    # true when this step's data updated the estimate

float64 c_front_variance        # N^2/rad^2
float64 c_rear_variance         # N^2/rad^2
float64 mu_variance             # 1
float64 excitation_front        # 0..1, how much the data have pinned C_f down (1 - sqrt(P / P_0))
float64 excitation_rear         # 0..1, the same for C_r
bool c_front_held               # true: this step's data did not teach C_f (estimate held)
bool c_rear_held
bool mu_held
bool c_front_clamped            # true: at a bound of the identifier's configuration
bool c_rear_clamped
bool mu_clamped                 # true: at a bound, or raised to what the axle forces prove
float64 slip_offset             # rad, learnt offset of delta - L r / v_x (sensor offsets)
