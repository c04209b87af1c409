# agents/: the per-vehicle shell (sblimp-agent) and its seams to the topics.

# sblimp_mission_topic: the one seam between the Mission topic and core's
# trajectory specs (used by the agent, sblimp-cmd and sblimp-launch).
add_library(sblimp_mission_topic STATIC src/mission_topic.cpp)
add_library(sblimp::mission_topic ALIAS sblimp_mission_topic)
target_include_directories(sblimp_mission_topic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sblimp_mission_topic PUBLIC sblimp::core sblimp::idl PRIVATE sblimp_warnings)

# sblimp-agent: added below
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
add_library(sblimp_agent STATIC src/agent_topics.cpp src/agent_node.cpp)
add_library(sblimp::agent ALIAS sblimp_agent)
target_include_directories(sblimp_agent PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sblimp_agent
  PUBLIC sblimp::core sblimp::idl sblimp::mission_topic
  PRIVATE sblimp::config spdlog::spdlog sblimp_warnings)
add_executable(sblimp-agent src/main.cpp)
target_link_libraries(sblimp-agent PRIVATE sblimp_agent sblimp::config CLI11::CLI11 spdlog::spdlog sblimp_warnings)
