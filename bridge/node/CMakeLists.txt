# sblimp_bridge_node: sblimp-bridge's DDS shell (the topic seam and the
# routing), around the connection layer, which has no DDS in it.
if(NOT SBLIMP_WITH_DDS)
  return()
endif()
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
add_library(sblimp_bridge_node STATIC src/bridge_topics.cpp src/bridge_node.cpp)
add_library(sblimp::bridge_node ALIAS sblimp_bridge_node)
target_include_directories(sblimp_bridge_node PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sblimp_bridge_node
  PUBLIC sblimp::connection sblimp::idl sblimp::config
  PRIVATE sblimp::common spdlog::spdlog sblimp_warnings)
add_executable(sblimp-bridge tools/sblimp_bridge.cpp)
target_link_libraries(sblimp-bridge PRIVATE sblimp_bridge_node CLI11::CLI11 spdlog::spdlog sblimp_warnings)
