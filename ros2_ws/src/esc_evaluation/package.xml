<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>esc_evaluation</name>
  <version>0.2.0</version>
  <description>Evaluation of the ESC: the paper's comparisons (Fig. 6-7) and the FMVSS 126 / UN GTR 8 sine-with-dwell test, from recorded bags.</description>
  <maintainer email="esc-stack@example.org">ESC stack maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>esc_common</exec_depend>
  <exec_depend>esc_pipeline</exec_depend>
  <exec_depend>esc_ros</exec_depend>
  <exec_depend>esc_bringup</exec_depend>
  <exec_depend>esc_plant_sim</exec_depend>
  <exec_depend>esc_supervisor</exec_depend>
  <exec_depend>esc_coordinator</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numba</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>esc_estimators</exec_depend>
  <!-- campaigns: Ray, Parquet rows, the progress bar -->
  <exec_depend>python3-ray-pip</exec_depend>
  <exec_depend>python3-pyarrow-pip</exec_depend>
  <exec_depend>python3-tqdm</exec_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-yaml</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
