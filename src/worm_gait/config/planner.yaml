# Parameters of the gait planner node (worm_gait planner), with their defaults.
# ros2 run worm_gait planner --ros-args -r __ns:=/worm --params-file config/planner.yaml
/**/planner:             # any namespace (a bare "planner" would match only /planner)
  ros__parameters:
    rate: 50.0              # joint_setpoints rate [Hz]
    status_rate: 5.0        # periodic gait/status rate [Hz]; also sent on every change
    # joint_names: [...]   # default: worm_description.robot (joint_1 at the head ... joint_N)
    trajectory: cubic       # cubic (thesis eq. 4.49) or quintic
    transition: joint       # joint (thesis: uniform) or anchored (docs/gait.md)
    stop_time: 1.0          # least duration of a return home [s]
    # Start-up gait (read-only; at run time send worm_msgs/GaitCommand on gait/command).
    start: false
    step_length: 0.02       # eta [m]
    phase_time: 1.0         # each transition [s]
    cycles: 0               # 0 = until stopped
    direction: 1            # 1 head-forward, -1 tail-forward
    stop_distance: 0.0      # halt below this range reading [m]; 0 = off
