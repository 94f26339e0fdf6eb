<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>landing_bringup</name>
  <version>0.1.0</version>
  <description>Starts the landing graph (the orchestrator land), records, replays and evaluates runs; the pose demo.</description>
  <maintainer email="dev@example.com">landing team</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>landing_common</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>aruco_pose</exec_depend>
  <exec_depend>ardrone_sim</exec_depend>
  <exec_depend>ardrone_driver</exec_depend>
  <exec_depend>landing_ekf</exec_depend>
  <exec_depend>landing_controller</exec_depend>
  <exec_depend>landing_bag</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
