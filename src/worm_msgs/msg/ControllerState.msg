# Telemetry of the joint controller (topic controller/state).

std_msgs/Header header
# Control law: 'pd', 'pid', 'fpid' or 'smc'.
string law
# 'servo' (output is a position target [rad]) or 'torque' (output is a joint torque [N·m]).
string mode
# Joint names; every array below is in this order.
string[] name
# Desired joint positions [rad].
float64[] desired
# Measured joint positions [rad].
float64[] measured
# Tracking error, desired - measured [rad].
float64[] error
# Output per joint: position target [rad] in servo mode, torque [N·m] in torque mode.
float64[] output
# The law's terms that add up to the output, for telemetry.
ControlComponent[] components
# True while the measurement is older than the stale timeout and the last command is held.
bool stale
