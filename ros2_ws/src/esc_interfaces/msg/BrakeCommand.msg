# Wheel brake pressure targets from the coordinator (paper Sec. VI, eq. 38).
uint16 VERSION=4                # 4: allocation_saturated
uint8 FL=0
uint8 FR=1
uint8 RL=2
uint8 RR=3

std_msgs/Header header          # stamp: of the SensorData sample it derives from
uint16 version
uint64 step

float64[4] pressure             # Pa, target wheel pressure: driver + ESC, after slip limiting
float64[4] esc_pressure         # Pa, ESC share at the hydraulics' build / release rates, before
                                # slip limiting
float64 driver_pressure         # Pa, master-cylinder pressure the targets include
bool[4] slip_limited            # wheel pressure reduced by the slip limiter
bool esc_active                 # any ESC pressure requested
bool safe_state                 # no usable input for this step (missing in time, invalid or
                                # non-finite): no ESC; the plant applies the true
                                # master-cylinder pressure (passive hydraulics)
bool master_relative            # the plant applies pressure + (true master-cylinder pressure
                                # - driver_pressure): conventional hydraulics (the driver's
                                # pressure reaches the wheels whatever the sensor reads), or a
                                # flagged master-cylinder sensor (driver_pressure an estimate)
bool allocation_saturated       # the allocation could not deliver |M_z|: every wheel it may
                                # use at its slip limit (the delivered moment is less)
