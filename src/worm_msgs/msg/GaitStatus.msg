# State of the gait planner (topic gait/status).

uint8 IDLE=0
uint8 RUNNING=1
uint8 PAUSED=2
uint8 STOPPING=3
uint8 HALTED=4

std_msgs/Header header
# IDLE (at home), RUNNING, PAUSED, STOPPING (returning home) or HALTED (obstacle).
uint8 state
# Gait cycles completed since the last START.
uint32 cycle
# Cycles requested by the running command; 0 = until stopped.
uint32 cycles_requested
# Name of the transition being played, e.g. 'home->A'; empty when idle.
string phase
# Progress through the current transition, 0..1.
float64 phase_progress
# Hump angle θ of the running gait [rad].
float64 hump_angle
# Step length η of the running gait [m].
float64 step_length
# Why the last command was refused or the gait halted; empty if nothing was refused.
string reason
