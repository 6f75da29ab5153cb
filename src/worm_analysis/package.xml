<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>worm_analysis</name>
  <version>0.1.0</version>
  <description>Comparison of hardware and twin runs from rosbag2 bags (report, plots) and the twin fitted to a run (worm bag compare | calibrate).</description>
  <maintainer email="worm-robot@users.noreply.github.com">Worm robot developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>worm_bag</exec_depend>
  <exec_depend>worm_description</exec_depend>
  <exec_depend>worm_sim</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <test_depend>worm_gait</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
