cmake_minimum_required(VERSION 3.8)
project(worm_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/ControlComponent.msg"
  "msg/ControllerState.msg"
  "msg/GaitCommand.msg"
  "msg/GaitStatus.msg"
  "msg/ServoState.msg"
  "msg/ServoStates.msg"
  "msg/TwinDivergence.msg"
  DEPENDENCIES std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
