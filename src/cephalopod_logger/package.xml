<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>cephalopod_logger</name>
  <version>0.1.0</version>
  <description>Records runs to rosbag2 MCAP bags, replays them, and exports them.</description>
  <maintainer email="maintainers@cephalopod-twin.invalid">Cephalopod twin maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>cephalopod_common</exec_depend>
  <exec_depend>cephalopod_msgs</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>cephalopod_common</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
