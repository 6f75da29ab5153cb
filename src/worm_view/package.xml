<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>worm_view</name>
  <version>0.1.0</version>
  <description>A Foxglove WebSocket view of the worm robot and its twin (foxglove SDK): the robot's topics as CDR, the URDF as assets, guarded commands from the browser, a layout.</description>
  <maintainer email="worm-robot@users.noreply.github.com">Worm robot developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>worm_description</exec_depend>
  <exec_depend>worm_common</exec_depend>
  <exec_depend>worm_dds</exec_depend>
  <exec_depend>worm_sim</exec_depend>
  <exec_depend>python3-foxglove-sdk-pip</exec_depend>
  <!-- foxglove-sdk has no rosdep key: pip install 'foxglove-sdk>=0.30.3,<0.31' -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-websockets</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
