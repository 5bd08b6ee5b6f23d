<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>cephalopod_control</name>
  <version>0.1.0</version>
  <description>Control of the vehicle: a Gymnasium environment around the in-process coupled vehicle, the pulse-rate PI controller (pure Python) and its speed_controller node.</description>
  <maintainer email="maintainers@cephalopod-twin.invalid">Cephalopod twin maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>cephalopod_common</exec_depend>
  <exec_depend>cephalopod_msgs</exec_depend>
  <exec_depend>cephalopod_sim</exec_depend>
  <exec_depend>cephalopod_driver</exec_depend>
  <exec_depend>cephalopod_study</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>cephalopod_runs</exec_depend>
  <exec_depend>python3-cma-pip</exec_depend>
  <exec_depend>python3-gymnasium-pip</exec_depend>
  <exec_depend>python3-psutil</exec_depend>
  <!-- gymnasium, cma (the tuning example) and moviepy (RecordVideo) are not in rosdep: pip (requirements.txt) -->
  <!-- learn_policy needs the optional extra rl (stable-baselines3, torch), in setup.py's extras_require -->
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-imageio-ffmpeg-pip</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
