# How far the twin's prediction is from the measured robot (topic twin/divergence).

std_msgs/Header header
# Joint names; every array below is in this order.
string[] name
# Latest error per joint, twin - hardware [rad].
float64[] error
# RMS of the error per joint over the window [rad].
float64[] rms
# Largest absolute error per joint over the window [rad].
float64[] max_abs
# RMS over all joints and the window [rad].
float64 rms_total
# Largest absolute error over all joints and the window [rad].
float64 max_total
# Estimated lag of the hardware behind the twin (positive: hardware later) [s].
float64 lag
# Length of the window the statistics cover [s].
float64 window
# The twin's own pace over its last diagnostics window: false when it fell behind real time
# (real-time factor below 0.99, or time dropped). A twin that is behind predicts a slower robot
# than the one measured: the statistics above then do not compare the robot with its twin.
bool keeping_time
# Real-time factor of the twin's physics over its last diagnostics window.
float64 real_time_factor
# Simulated time the twin has dropped since it started, to stay with the clock [s].
float64 dropped
