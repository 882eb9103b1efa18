<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>esc_pipeline</name>
  <version>0.2.0</version>
  <description>The assembled ESC: estimator, tire identifier, MPC supervisor and brake coordinator stepped in one process (the same cores as the nodes), the offline closed loop with the plant, and the ESC benchmark. Every runner (bus tests, evaluation, benchmarks) uses it.</description>
  <maintainer email="esc-stack@example.org">ESC stack maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>esc_common</exec_depend>
  <exec_depend>esc_estimators</exec_depend>
  <exec_depend>esc_supervisor</exec_depend>
  <exec_depend>esc_coordinator</exec_depend>
  <exec_depend>esc_plant_sim</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-osqp-pip</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>esc_ros</test_depend>
  <test_depend>python3-yaml</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
