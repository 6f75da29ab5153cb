# Parameters of the digital twin node (worm_sim twin), with their defaults.
# ros2 run worm_sim twin --ros-args -r __ns:=/worm --params-file config/twin.yaml
# Read-only unless marked "runtime" (those may change with a parameter update; bad values are
# refused with the reason). See docs/sim.md, "The twin node".
/**/twin:                  # the node named twin in any namespace (a bare "twin" matches /twin only)
  ros__parameters:
    mode: sim                   # sim | shadow | twin
    control: servo              # servo (joint_commands position) | torque (effort; sim, twin)
    surface: wood               # wood | paper | rugged_fabric | smooth_fabric | a mu, e.g. 0.35
    friction: kinetic           # kinetic | static: which mu of a preset the ground gets
    scene: ''                   # obstacles: a .yaml path or inline YAML; '' for none, e.g.
    # scene: "{obstacles: [{name: box, size: [0.02, 0.4, 0.2], position: [0.31, 0.0, 0.1]}]}"
    physics_rate: 500.0         # [Hz], 60..20000 (real time on 2 cores: docs/sim.md)
    solver_iterations: 50       # 1..1000
    solver_residual_threshold: 0.0001  # the solver stops below it, (0, 0.01]
    gui: false                  # true opens the PyBullet GUI (needs a display)
    servo_time_constant: 0.02   # servo position response [s]
    servo_delay: 0.0            # command-to-setpoint latency [s], 0..1 (worm bag calibrate)
    servo_max_speed: 0.0        # servo speed limit [rad/s]; 0: the rated speed (robot.py)
    shadow_time_constant: 0.005 # runtime; shadow: joints follow the measurement [s]
    divergence_threshold: 0.05  # runtime; twin: WARN above this window RMS error [rad]
    divergence_window: 2.0      # runtime; twin: window of the divergence statistics [s]
    seed: 0                     # range noise seed
    sensor:                     # the ray-cast range sensor on range_link (HC-SR04-like)
      field_of_view: 0.2617993877991494   # full cone [rad] (15 deg)
      ray_count: 16
      min_range: 0.02           # [m]
      max_range: 4.0            # [m]
      rate: 20.0                # [Hz]
      mount_xyz: [0.0, 0.0, 0.0]  # offset from range_link [m]
      mount_pitch: 0.0          # down from range_link [rad]
      noise: 0.0                # Gaussian sigma [m]
    joint_names: [joint_1, joint_2, joint_3, joint_4, joint_5]   # head end first
    real_time: true             # false: as fast as possible, publishing /clock
    publish_rate: 50.0          # runtime; physics advance + publish rate [Hz] (the bus: 50 Hz)
    diagnostics_rate: 1.0       # runtime; /diagnostics [Hz]
    max_catch_up: 0.5           # runtime; real time: largest backlog run in one tick [s]
    publish_tf: true            # odom -> base_link on /tf
