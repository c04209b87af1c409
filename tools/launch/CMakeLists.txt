# sblimp-launch: the world, an agent per blimp and the recorder from one
# swarm file, supervised, with a live view and a run folder at the end.
# The children are this build's binaries (SBLIMP_BIN_DIR overrides).
# The world's and the bridge's summaries, read from their JSON files.
add_library(sblimp_launch_summaries STATIC run_summaries.cpp)
target_include_directories(sblimp_launch_summaries PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sblimp_launch_summaries PUBLIC sblimp_report PRIVATE sblimp_warnings)
add_executable(sblimp-launch main.cpp children.cpp live_view.cpp)
target_link_libraries(sblimp-launch PRIVATE sblimp::config sblimp::physics sblimp::idl sblimp_report
  sblimp_launch_summaries CLI11::CLI11 sblimp_warnings)
target_compile_definitions(sblimp-launch PRIVATE
  SBLIMP_SIM_EXE="$<TARGET_FILE:sblimp-sim>"
  SBLIMP_AGENT_EXE="$<TARGET_FILE:sblimp-agent>"
  SBLIMP_RECORD_EXE="$<TARGET_FILE:sblimp-record>"
  SBLIMP_BRIDGE_EXE="$<TARGET_FILE:sblimp-bridge>"
  SBLIMP_LOOPBACK_XML="${PROJECT_SOURCE_DIR}/deploy/cyclonedds/loopback.xml")
# Building the launcher builds what it launches.
add_dependencies(sblimp-launch sblimp-sim sblimp-agent sblimp-record sblimp-bridge)
if(TARGET sblimp-report)
  target_compile_definitions(sblimp-launch PRIVATE SBLIMP_REPORT_EXE="$<TARGET_FILE:sblimp-report>")
  add_dependencies(sblimp-launch sblimp-report)
else()
  target_compile_definitions(sblimp-launch PRIVATE SBLIMP_REPORT_EXE="sblimp-report")
endif()
