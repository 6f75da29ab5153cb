# Every servo on the bus (topic servo_states).

std_msgs/Header header
ServoState[] servos
