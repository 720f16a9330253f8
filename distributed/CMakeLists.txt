asymtre_library(distributed
  SOURCES
    asymtre_d.cpp
    asymtre_d_agent.cpp
    byte_codec.cpp
    capability_wire.cpp
    central_protocol.cpp
    event_queue.cpp
    execution.cpp
    host.cpp
    hosting.cpp
    knowledge_base.cpp
    moment_triggers.cpp
    network.cpp
    realtime_runtime.cpp
    replicated_protocol.cpp
    retransmission.cpp
    screening.cpp
    robot_knowledge.cpp
    simulator.cpp
    faults.cpp
    timeline.cpp
    trace.cpp
    wire.cpp
  PUBLIC_DEPS asymtre::core asymtre::centralized
  PRIVATE_HEADERS hosting.hpp planning_node.hpp)
