# Between the programs: the protocol's rules (no DDS) and the DDS layer that carries them.
# Neither ever solves: no optimizer, no planner.
add_subdirectory(protocol)   # tlqr_protocol: messages, server membership, reply fencing
add_subdirectory(dds)        # tlqr_dds:      Cyclone DDS handles, topics, QoS, IDL mapping
add_subdirectory(ros2)       # tlqr_ros2:     the ROS 2 names, QoS, IDL and mapping (docs/ros2.md)
