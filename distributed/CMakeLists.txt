asymtre_library(distributed
  SOURCES
    asymtre_d.cpp
    asymtre_d_agent.cpp
    byte_codec.cpp
    capability_wire.cpp
    central_node.cpp
    central_protocol.cpp
    dds_runtime.cpp
    event_queue.cpp
    execution.cpp
    host.cpp
    hosting.cpp
    knowledge_base.cpp
    moment_triggers.cpp
    plan_cache.cpp
    planning_node.cpp
    planning_result.cpp
    network.cpp
    realtime_runtime.cpp
    replicated_protocol.cpp
    retransmission.cpp
    screening.cpp
    robot_knowledge.cpp
    simulator.cpp
    team_change.cpp
    faults.cpp
    timeline.cpp
    trace.cpp
    wire.cpp
  PUBLIC_DEPS asymtre::core asymtre::centralized
  PRIVATE_DEPS CycloneDDS::ddsc
  PRIVATE_HEADERS hosting.hpp network_stats.hpp planning_node.hpp)

# The DDS data types (ROS 2 naming, idl/asymtre_msgs.idl), compiled by idlc into the library
# itself: idlc_generate's INTERFACE target is not linked (it would have to be exported).
idlc_generate(TARGET asymtre_dds_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/idl/asymtre_msgs.idl)
get_target_property(asymtre_dds_idl_sources asymtre_dds_idl INTERFACE_SOURCES)
target_sources(asymtre_distributed PRIVATE ${asymtre_dds_idl_sources})
target_include_directories(asymtre_distributed PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
add_dependencies(asymtre_distributed asymtre_dds_idl_generate)
