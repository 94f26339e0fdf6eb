<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ardrone_sim</name>
  <version>0.1.0</version>
  <description>Simulated AR.Drone 2.0: camera rendering with exact ground truth, a motion model, and the drone side of the wire protocol.</description>
  <maintainer email="dev@example.com">landing team</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>ardrone_driver</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>landing_common</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-opencv</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
