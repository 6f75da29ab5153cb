# Parameters of the LX-16A bus node (worm_driver bus), with their defaults. Per-joint values come
# from worm_description.robot (thesis homes); `worm bus calibrate-home -o FILE` writes ids and homes.
# ros2 run worm_driver bus --ros-args -r __ns:=/worm --params-file config/bus.yaml
# All may change while the node runs (a new port or baud reconnects) but ids and joint_names.
/**/bus:                    # any namespace (a bare "bus" would match only /bus)
  ros__parameters:
    port: /dev/ttyUSB0      # serial port of the bus adapter
    baud: 115200
    ids: [1, 2, 3, 4, 5]    # servo ID of each joint, in joint order
    joint_names: [joint_1, joint_2, joint_3, joint_4, joint_5]
    homes: [498, 415, 548, 476, 366]    # servo units at joint angle 0
    directions: [1, 1, 1, 1, 1]         # +1 or -1
    lower_limits: [-1.5707963267948966, -1.5707963267948966, -1.5707963267948966, -1.5707963267948966, -1.5707963267948966]   # [rad]
    upper_limits: [1.5707963267948966, 1.5707963267948966, 1.5707963267948966, 1.5707963267948966, 1.5707963267948966]        # [rad]
    clamp: false            # clamp out-of-limit commands (warning) instead of refusing them
    read_rate: 50.0         # position reads and joint_states [Hz]
    telemetry_rate: 2.0     # temperature, voltage, load reads and servo_states [Hz]
    move_time: elapsed      # elapsed (time since the previous command, clamped) or fixed
    move_time_ms: 100       # fixed moves and the first move after idle [ms]
    move_time_min_ms: 20
    move_time_max_ms: 1000
    first_move_speed: 2.0   # [rad/s] fastest first move after idle, watchdog or reconnect
    watchdog_timeout: 0.5   # [s] without joint_commands before on_timeout
    on_timeout: hold        # hold (MOVE_STOP) or unload (torque off)
    on_shutdown: hold       # hold or unload, applied before the node exits
    echo: auto              # off (Hiwonder USB/TTL board), on (one-wire adapter), auto
    timeout: 0.05           # reply timeout of one attempt [s]
    min_timeout: 0.0025     # [s] shortest attempt once reply times are measured (then 2x a retry)
    retries: 2              # extra attempts of a failed read
    temperature_warn: 65.0  # [degC]
    temperature_error: 75.0 # [degC]: the servo is unloaded, ERROR
    voltage_min: 6.0        # [V]: outside [voltage_min, voltage_max] the servo is unloaded
    voltage_max: 8.4        # [V]
    voltage_warn_margin: 0.3    # WARN below voltage_min + margin [V]
    stale_after: 2.0        # servo data older than this is STALE [s]
    missing_after: 3        # failed reads in a row before a servo is reported missing
    missing_retry: 0.5      # [s] between single-attempt retries of a missing servo
    reconnect_min: 0.05     # [s] first reconnect delay; doubles up to reconnect_max
    reconnect_max: 0.4      # [s]
    motor_speed_max: 5.5115660589294615   # [rad/s] fastest motor_speeds value (rated speed)
    motor_timeout: 1.0      # [s] a motor_speeds setting lasts this long unless set again
