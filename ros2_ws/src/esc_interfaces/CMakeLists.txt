cmake_minimum_required(VERSION 3.16)
project(esc_interfaces)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

set(msg_files
  "msg/SensorData.msg"
  "msg/VehicleState.msg"
  "msg/TireParameters.msg"
  "msg/YawMomentCommand.msg"
  "msg/SupervisorDebug.msg"
  "msg/BrakeCommand.msg"
  "msg/PlantTruth.msg"
)

set(srv_files
  "srv/ResetRun.srv"
)

rosidl_generate_interfaces(${PROJECT_NAME}
  ${msg_files}
  ${srv_files}
  DEPENDENCIES std_msgs
)

# The .msg texts are installed so the recorder can register them in bags.
install(FILES ${msg_files} DESTINATION share/${PROJECT_NAME}/msg)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
