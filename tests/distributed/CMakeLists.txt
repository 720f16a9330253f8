asymtre_test_suite(distributed
  SOURCES
    asymtre_d_test.cpp
    dds_runtime_test.cpp
    event_queue_test.cpp
    execution_test.cpp
    faults_test.cpp
    moment_triggers_test.cpp
    realtime_runtime_test.cpp
    screening_test.cpp
    robot_knowledge_test.cpp
    simulator_test.cpp
    timeline_test.cpp
    wire_test.cpp
  DEPS asymtre::distributed asymtre::compare)  # judged_run.hpp: the boundary's judgement

# The central and replicated protocols and their capability codec (Table V rows 2 and 3).
asymtre_test_suite(protocols
  SOURCES
    capability_wire_test.cpp
    central_protocol_test.cpp
    golden_trace_test.cpp
    retransmission_test.cpp
  DEPS asymtre::distributed asymtre::compare)

# Issue 10 item 5: forged and inconsistent messages injected through the runtime.
asymtre_test_suite(hostile
  SOURCES
    hostile_messages_test.cpp
  DEPS asymtre::distributed asymtre::compare)

# Timing models of the network (ideal and the paper's 802.11b medium).
asymtre_test_suite(network
  SOURCES
    network_test.cpp
  DEPS asymtre::distributed)
