# The worm scenarios in containers, on the host's network so they talk to the host's ROS 2 nodes
# (and to other machines of the same ROS_DOMAIN_ID). From the repository root:
#   docker compose -f docker/compose.yaml --profile sim up
#   WORM_PORT=/dev/ttyUSB0 docker compose -f docker/compose.yaml --profile hardware up
#   docker compose -f docker/compose.yaml run --rm sim \
#     ros2 launch worm_bringup sim.launch.yaml start:=true cycles:=3
#   docker compose -f docker/compose.yaml --profile test run --rm test
# Environment: ROS_DOMAIN_ID (default 0), RMW_IMPLEMENTATION and ROS_AUTOMATIC_DISCOVERY_RANGE
# (passed through when set), WORM_PORT (the host's serial device, default /dev/ttyUSB0),
# WORM_OUT (the host folder for bags, default ./out at the repository root).
name: worm

x-worm: &worm
  image: worm:jazzy
  build:
    context: ..
    dockerfile: docker/Dockerfile
  # Host networking for DDS discovery; host IPC and PID namespaces so that Fast DDS's
  # shared-memory transport works between the containers and the host's processes (the
  # container user is uid 1000, so the host user can open its segments).
  network_mode: host
  ipc: host
  pid: host
  environment:
    ROS_DOMAIN_ID: ${ROS_DOMAIN_ID:-0}
    RMW_IMPLEMENTATION: ${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}
    ROS_AUTOMATIC_DISCOVERY_RANGE: ${ROS_AUTOMATIC_DISCOVERY_RANGE:-SUBNET}
  volumes:
    - ${WORM_OUT:-../out}:/ws/out
  # ros2 launch shuts its nodes down cleanly on SIGINT.
  stop_signal: SIGINT

x-serial: &serial
  devices:
    - ${WORM_PORT:-/dev/ttyUSB0}:/dev/ttyUSB0
  group_add:
    - dialout

services:
  sim:
    <<: *worm
    profiles: [sim]
    command: [ros2, launch, worm_bringup, sim.launch.yaml, gui:=false]

  hardware:
    <<: [*worm, *serial]
    profiles: [hardware]
    command: [ros2, launch, worm_bringup, hardware.launch.yaml, port:=/dev/ttyUSB0]

  twin:
    <<: [*worm, *serial]
    profiles: [twin]
    command: [ros2, launch, worm_bringup, twin.launch.yaml, port:=/dev/ttyUSB0, gui:=false]

  test:
    <<: *worm
    profiles: [test]
    command: [bash, -c, 'colcon test --event-handlers console_cohesion+ && colcon test-result --verbose']
