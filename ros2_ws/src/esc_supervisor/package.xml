<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>esc_supervisor</name>
  <version>0.2.0</version>
  <description>MPC supervisor of the ESC (Choi and Choi 2014, Sec. III-V) and baseline controllers.</description>
  <maintainer email="esc-stack@example.org">ESC stack maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>std_srvs</exec_depend>
  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>esc_common</exec_depend>
  <exec_depend>esc_ros</exec_depend>
  <exec_depend>esc_interfaces</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-scipy</test_depend>
  <test_depend>python3-osqp-pip</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
