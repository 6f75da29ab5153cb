# The real robot: LX-16A bus node on a serial port + planner + controller.
launch:
- arg: {name: namespace, default: worm, description: namespace of every node}
- arg: {name: port, default: /dev/ttyUSB0, description: serial port of the LX-16A adapter}
- arg: {name: law, default: pd, description: 'control law: pd, pid, fpid or smc'}
- arg: {name: kp, default: '0.25', description: 'proportional gain (thesis hardware gain 0.7)'}
- arg: {name: step, default: '0.02', description: 'step length eta per gait cycle [m]'}
- arg: {name: phase_time, default: '1.0', description: 'duration of each gait transition [s]'}
- arg: {name: transition, default: joint, description: 'gait joint paths: joint (thesis) or anchored (docs/gait.md)'}
- arg: {name: cycles, default: '0', description: 'gait cycles to run; 0 = until stopped'}
- arg: {name: start, default: 'false', description: 'start the gait at once'}
- arg: {name: record, default: 'false', description: 'record every topic into a bag'}
- arg: {name: bag, default: '', description: 'bag directory (default rosbag2_<date>)'}
- arg: {name: view, default: 'false', description: 'serve the live view on Foxglove WebSocket (worm_view, docs/view.md)'}
- arg: {name: view_port, default: '8765', description: 'port of the live view (127.0.0.1)'}
- group:
    children:
    - push-ros-namespace: {namespace: $(var namespace)}
    - node:
        pkg: worm_driver
        exec: bus
        name: bus
        on_exit: shutdown     # no bus, no robot: the launch ends (ros2 launch and worm launch)
        param:
        - {from: $(find-pkg-share worm_driver)/config/bus.yaml}
        - {name: port, value: $(var port)}
    - include:
        file: $(find-pkg-share worm_bringup)/launch/motion.launch.yaml
        arg:
        - {name: law, value: $(var law)}
        - {name: kp, value: $(var kp)}
        - {name: mode, value: servo}
        - {name: step, value: $(var step)}
        - {name: phase_time, value: $(var phase_time)}
        - {name: transition, value: $(var transition)}
        - {name: cycles, value: $(var cycles)}
        - {name: start, value: $(var start)}
- node:
    if: $(var record)
    pkg: worm_bag
    exec: record
    name: recorder
    args: --output=$(var bag) --all
- node:
    if: $(var view)
    pkg: worm_view
    exec: view
    name: view
    namespace: $(var namespace)
    param:
    - {name: namespace, value: /$(var namespace)}
    - {name: port, value: $(var view_port)}
