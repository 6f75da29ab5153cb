# tf2_msgs/msg/TFMessage alone, for the PyPI ROS 2 wheels, which do not carry tf2_msgs (a ROS
# installation has the whole package: there this folder is not built). Same definition, so the
# same type hash as Jazzy's (tests/test_rclpy_interfaces.py).
cmake_minimum_required(VERSION 3.8)
project(tf2_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TFMessage.msg"
  DEPENDENCIES geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
