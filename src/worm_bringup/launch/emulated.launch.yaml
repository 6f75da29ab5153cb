# The whole twin with no hardware: a virtual LX-16A bus on a pseudo-terminal, the bus node on
# it, the twin beside it in mode twin, planner and controller (twin.launch.yaml on a virtual port).
launch:
- arg: {name: namespace, default: worm, description: namespace of every node}
- arg: {name: port, default: /tmp/worm_virtual_lx16a, description: link to the virtual bus pty}
- arg: {name: wire_timing, default: 'true', description: '115200-baud byte time and latency'}
- arg: {name: surface, default: wood, description: 'wood, paper, rugged_fabric, smooth_fabric'}
- arg: {name: scene, default: '', description: 'obstacles: a scene .yaml path, or empty'}
- arg: {name: law, default: pd, description: 'control law: pd, pid, fpid or smc'}
- arg: {name: kp, default: '0.25', description: 'proportional gain (thesis hardware gain 0.7)'}
- arg: {name: step, default: '0.02', description: 'step length eta per gait cycle [m]'}
- arg: {name: phase_time, default: '1.0', description: 'duration of each gait transition [s]'}
- arg: {name: transition, default: joint, description: 'gait joint paths: joint (thesis) or anchored (docs/gait.md)'}
- arg: {name: cycles, default: '0', description: 'gait cycles to run; 0 = until stopped'}
- arg: {name: start, default: 'false', description: 'start the gait at once'}
- arg: {name: stop_distance, default: '0.0', description: 'start-up gait: halt below this range [m]; 0 = off (a gait/command carries its own)'}
- arg: {name: gui, default: 'false', description: 'open the PyBullet window'}
- arg: {name: physics_rate, default: '500.0', description: 'twin physics rate [Hz] (docs/sim.md)'}
- arg: {name: solver_iterations, default: '50', description: 'twin solver iterations'}
- arg: {name: record, default: 'false', description: 'record every topic into a bag'}
- arg: {name: bag, default: '', description: 'bag directory (default rosbag2_<date>)'}
- arg: {name: view, default: 'false', description: 'serve the live view on Foxglove WebSocket (worm_view, docs/view.md)'}
- arg: {name: view_port, default: '8765', description: 'port of the live view (127.0.0.1)'}
- node:
    if: $(var wire_timing)
    pkg: worm_driver
    exec: virtual_bus
    name: virtual_bus
    on_exit: shutdown         # it stands in for the hardware: no bus, no robot
    args: --link $(var port) --wire-timing
- node:
    unless: $(var wire_timing)
    pkg: worm_driver
    exec: virtual_bus
    name: virtual_bus
    on_exit: shutdown         # it stands in for the hardware: no bus, no robot
    args: --link $(var port)
- include:
    file: $(find-pkg-share worm_bringup)/launch/twin.launch.yaml
    arg:
    - {name: namespace, value: $(var namespace)}
    - {name: port, value: $(var port)}
    - {name: surface, value: $(var surface)}
    - {name: scene, value: $(var scene)}
    - {name: law, value: $(var law)}
    - {name: kp, value: $(var kp)}
    - {name: step, value: $(var step)}
    - {name: phase_time, value: $(var phase_time)}
    - {name: transition, value: $(var transition)}
    - {name: cycles, value: $(var cycles)}
    - {name: start, value: $(var start)}
    - {name: stop_distance, value: $(var stop_distance)}
    - {name: gui, value: $(var gui)}
    - {name: physics_rate, value: $(var physics_rate)}
    - {name: solver_iterations, value: $(var solver_iterations)}
    - {name: record, value: $(var record)}
    - {name: bag, value: $(var bag)}
    - {name: view, value: $(var view)}
    - {name: view_port, value: $(var view_port)}
