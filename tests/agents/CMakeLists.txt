# Tests of agents/. DDS domains used: 170 mission_topic, 176..178 agent_node, 203..205 agent_seam.
sblimp_add_gtest(NAME agents_mission_topic_test SOURCES mission_topic_test.cpp
  LIBS sblimp::mission_topic LABELS "unit;dds" DDS_DOMAIN 170)

# The agent's lockstep start and its one world, in process (domains 176-178).
sblimp_add_gtest(NAME agents_agent_node_test SOURCES agent_node_test.cpp
  LIBS sblimp::agent sblimp::config LABELS "unit;dds" DDS_DOMAIN 176)
target_compile_definitions(agents_agent_node_test PRIVATE
  SBLIMP_SWARMS_DIR="${PROJECT_SOURCE_DIR}/deploy/swarms")

# The agent's seam against hostile ticks, samples and missions, in process
# (domains 203-205).
sblimp_add_gtest(NAME agents_agent_seam_test SOURCES agent_seam_test.cpp
  LIBS sblimp::agent sblimp::config sblimp::mission_topic LABELS "unit;dds" DDS_DOMAIN 203)
target_compile_definitions(agents_agent_seam_test PRIVATE
  SBLIMP_SWARMS_DIR="${PROJECT_SOURCE_DIR}/deploy/swarms")
