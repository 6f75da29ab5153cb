<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>worm_bringup</name>
  <version>0.1.0</version>
  <description>Bring-up of the worm robot: one launch file per scenario (hardware, sim, twin, emulated), the RViz view, and the main job that runs the whole twin on the virtual LX-16A bus.</description>
  <maintainer email="worm-robot@users.noreply.github.com">Worm robot developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>worm_common</exec_depend>
  <exec_depend>worm_driver</exec_depend>
  <exec_depend>worm_sim</exec_depend>
  <exec_depend>worm_gait</exec_depend>
  <exec_depend>worm_control</exec_depend>
  <exec_depend>worm_bag</exec_depend>
  <exec_depend>worm_analysis</exec_depend>
  <exec_depend>worm_cli</exec_depend>
  <exec_depend>worm_msgs</exec_depend>
  <exec_depend>launch_yaml</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>ros2bag</exec_depend>
  <exec_depend>rosbag2_storage_mcap</exec_depend>
  <exec_depend>robot_state_publisher</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>rviz2</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
