# A command to the gait planner (worm_gait planner, topic gait/command).
# Published reliable + transient local, depth 1, so a planner that starts late gets the last one.

uint8 START=1
uint8 STOP=2
uint8 PAUSE=3
uint8 RESUME=4

int8 HEAD_FORWARD=1
int8 TAIL_FORWARD=-1

std_msgs/Header header
# START, STOP (return home along a trajectory), PAUSE (hold at the current setpoint), RESUME.
uint8 action
# Step length η: head displacement per gait cycle [m]; > 0. Ignored by STOP, PAUSE and RESUME.
float64 step_length
# Duration of each transition of the cycle (home->A, A->B, B->home) [s]; > 0.
float64 phase_time
# Number of gait cycles to run; 0 runs until stopped.
uint32 cycles
# HEAD_FORWARD (home->A->B->home) or TAIL_FORWARD (the reverse order). 0 means HEAD_FORWARD.
int8 direction
# Range reading below which the gait halts at the end of the current phase [m]; 0 disables it.
float64 stop_distance
