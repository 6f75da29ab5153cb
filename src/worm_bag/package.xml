<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>worm_bag</name>
  <version>0.1.0</version>
  <description>rosbag2 bags without ROS: the recorder (worm bag record, ros2 run worm_bag record) and a reader.</description>
  <maintainer email="worm-robot@users.noreply.github.com">Worm robot developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>worm_common</exec_depend>
  <exec_depend>worm_dds</exec_depend>
  <exec_depend>worm_cli</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
