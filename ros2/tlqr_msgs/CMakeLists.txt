cmake_minimum_required(VERSION 3.8)
project(tlqr_msgs)

# The interface of the tlqr server's ROS 2 door (docs/ros2.md). Built by colcon in a ROS 2
# workspace; the tlqr build itself does not use this file (it compiles the same types from
# the IDL that rosidl derives from these files, see docs/ros2.md).
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Obstacle.msg"
  "msg/ModelDefinition.msg"
  "msg/PlanRequest.msg"
  "msg/Policy.msg"
  "msg/TrackingReport.msg"
  "msg/ReplanEvent.msg"
  "srv/Plan.srv"
  DEPENDENCIES builtin_interfaces std_msgs)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
