# Planner and controller: what every scenario runs between gait commands and joint commands.
# Included by the scenario files, inside their namespace.
launch:
- arg: {name: law, default: pd, description: 'control law: pd, pid, fpid or smc'}
- arg: {name: mode, default: servo, description: 'servo (position targets) or torque (sim only)'}
- arg: {name: kp, default: '0.25', description: 'proportional gain (thesis hardware gain 0.7; see docs/bringup.md)'}
- arg: {name: step, default: '0.02', description: 'step length eta per gait cycle [m]'}
- arg: {name: phase_time, default: '1.0', description: 'duration of each gait transition [s]'}
- arg: {name: transition, default: joint, description: 'gait joint paths: joint (thesis) or anchored (docs/gait.md)'}
- arg: {name: cycles, default: '0', description: 'gait cycles to run; 0 = until stopped'}
- arg: {name: start, default: 'false', description: 'start the gait at once, without a gait/command'}
- arg: {name: stop_distance, default: '0.0', description: 'start-up gait: halt below this range [m]; 0 = off (a gait/command carries its own)'}
- node:
    pkg: worm_gait
    exec: planner
    name: planner
    param:
    - {from: $(find-pkg-share worm_gait)/config/planner.yaml}
    - {name: start, value: $(var start)}
    - {name: step_length, value: $(var step)}
    - {name: phase_time, value: $(var phase_time)}
    - {name: transition, value: $(var transition)}
    - {name: cycles, value: $(var cycles)}
    - {name: stop_distance, value: $(var stop_distance)}
- node:
    pkg: worm_control
    exec: controller
    name: controller
    on_exit: shutdown         # nothing may drive the joints without it: the launch ends
    param:
    - {from: $(find-pkg-share worm_control)/config/controller.yaml}
    - {name: law, value: $(var law)}
    - {name: mode, value: $(var mode)}
    - {name: kp, value: $(var kp)}
