<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>esc_bringup</name>
  <version>0.2.0</version>
  <description>Starts the ESC stack as separate processes for a scenario (launch is not installable here), records it and prints a summary.</description>
  <maintainer email="esc-stack@example.org">ESC stack maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>esc_interfaces</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>domain_coordinator</exec_depend>
  <exec_depend>esc_common</exec_depend>
  <exec_depend>esc_pipeline</exec_depend>
  <exec_depend>esc_ros</exec_depend>
  <exec_depend>esc_plant_sim</exec_depend>
  <exec_depend>esc_estimators</exec_depend>
  <exec_depend>esc_supervisor</exec_depend>
  <exec_depend>esc_coordinator</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-websockets</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>diagnostic_msgs</test_depend>
  <test_depend>rosgraph_msgs</test_depend>
  <test_depend>esc_interfaces</test_depend>
  <test_depend>python3-mcap-pip</test_depend>
  <test_depend>python3-rosbags-pip</test_depend>
  <test_depend>python3-mcap-ros2-support-pip</test_depend>
  <test_depend>std_msgs</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
