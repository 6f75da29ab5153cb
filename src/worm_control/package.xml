<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>worm_control</name>
  <version>0.1.0</version>
  <description>Dynamics models of the worm robot and its PD, PID, fractional PID and sliding-mode controllers, with the controller node.</description>
  <maintainer email="worm-robot@users.noreply.github.com">Worm robot developers</maintainer>
  <license>Apache-2.0</license>

  <depend>worm_description</depend>
  <!-- the node and its `worm` verb only; the cores need worm_description alone -->
  <exec_depend>worm_common</exec_depend>
  <exec_depend>trajectory_msgs</exec_depend>
  <exec_depend>worm_gait</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>worm_sim</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
