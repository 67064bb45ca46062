# derg::dds — the swarm as separate processes over DDS (docs/dds.md): the agent's step without a
# transport (agent_core), the coordinator's record and metrics (swarm_record), the distributed
# run (swarm_run) and the Cyclone DDS transport (dds_transport), with the wire types generated
# from derg_wire.idl by Cyclone's idlc at build time; the viewer of `derg gui --dds` (swarm_viewer).
enable_language(C)
idlc_generate(TARGET derg_wire FILES ${CMAKE_CURRENT_SOURCE_DIR}/derg_wire.idl)
# The ROS 2 types Crazyswarm2 speaks, under their wire names (crazyswarm.h).
idlc_generate(TARGET derg_ros2_wire FILES ${CMAKE_CURRENT_SOURCE_DIR}/ros2_wire.idl)
add_library(derg_dds STATIC agent_core.cpp swarm_record.cpp swarm_run.cpp dds_transport.cpp crazyswarm.cpp
  swarm_viewer.cpp)
add_library(derg::dds ALIAS derg_dds)
target_link_libraries(derg_dds PUBLIC derg::scenario PRIVATE derg_wire derg_ros2_wire CycloneDDS::ddsc derg_warnings)
