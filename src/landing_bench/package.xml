<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>landing_bench</name>
  <version>0.1.0</version>
  <description>Benchmarks and campaigns of the landing system: the closed loop with the AR.Drone motion model, whole simulated landings, replays, the pose estimator, the driver and DDS.</description>
  <maintainer email="dev@example.com">landing team</maintainer>
  <license>Apache-2.0</license>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>landing_common</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>ardrone_sim</exec_depend>
  <exec_depend>ardrone_driver</exec_depend>
  <exec_depend>aruco_pose</exec_depend>
  <exec_depend>landing_controller</exec_depend>
  <exec_depend>landing_ekf</exec_depend>
  <exec_depend>landing_bringup</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-filterpy</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
