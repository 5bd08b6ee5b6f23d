<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>cephalopod_bringup</name>
  <version>0.1.0</version>
  <description>Brings the simulator, driver and logger up as separate processes; voltage commands; system benchmark.</description>
  <maintainer email="maintainers@cephalopod-twin.invalid">Cephalopod twin maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>cephalopod_sim</exec_depend>
  <exec_depend>cephalopod_driver</exec_depend>
  <exec_depend>cephalopod_logger</exec_depend>
  <exec_depend>cephalopod_study</exec_depend>
  <exec_depend>cephalopod_common</exec_depend>
  <exec_depend>cephalopod_msgs</exec_depend>
  <exec_depend>cephalopod_control</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>cephalopod_common</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
