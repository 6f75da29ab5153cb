# One LX-16A servo as the bus driver last read it.

uint8 MODE_SERVO=0
uint8 MODE_MOTOR=1

# Bus ID of the servo (0..253).
uint8 id
# Joint the servo drives, e.g. 'joint_1'.
string joint
# Raw POS_READ value [servo units of 0.24 deg]; may be negative.
int16 position_units
# Joint angle mapped from the raw value with home and direction [rad].
float64 position
# Temperature [deg C].
uint8 temperature
# Supply voltage [V].
float32 voltage
# True if the motor is loaded (holds torque), false if unloaded.
bool loaded
# MODE_SERVO or MODE_MOTOR.
uint8 mode
# True if the servo answered the last read.
bool responding
# Requests to this servo that timed out, since the driver started.
uint32 timeouts
# Replies from this servo that failed the checksum or were malformed.
uint32 bad_replies
# Why the driver made this servo safe (over-temperature, voltage, ...); empty if healthy.
string fault
