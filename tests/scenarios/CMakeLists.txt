# Scenario tests: the paper's experiments flown end to end through
# sblimp-launch (world, agent processes, recorder) and scored from the
# recording. Label "scenario": Release only (ASan runs "unit"). DDS
# domains 130..134, 140..149 and 190..192.
find_package(SQLite3 REQUIRED)
sblimp_add_gtest(NAME scenario_test SOURCES scenario_test.cpp
  LIBS sblimp_report sblimp_record SQLite::SQLite3 sblimp_test_cpu_share LABELS "scenario;dds" DDS_DOMAIN 140)
target_compile_definitions(scenario_test PRIVATE
  SBLIMP_LAUNCH_PATH="$<TARGET_FILE:sblimp-launch>"
  SBLIMP_CMD_PATH="$<TARGET_FILE:sblimp-cmd>"
  SBLIMP_CHAOS_PATH="$<TARGET_FILE:sblimp-chaos>"
  SBLIMP_SCENARIOS_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  SBLIMP_SCENARIO_WORK="${CMAKE_CURRENT_BINARY_DIR}/runs")
add_dependencies(scenario_test sblimp-launch sblimp-cmd sblimp-chaos)
# Each case runs several processes in lockstep: run them one at a time so
# a busy 2-core machine does not stretch a tick past its timeout.
set(serial "${CMAKE_CURRENT_BINARY_DIR}/scenario_serial.cmake")
file(WRITE ${serial}
  "if(scenario_test_TESTS)\n"
  "  set_tests_properties(\${scenario_test_TESTS} PROPERTIES RUN_SERIAL TRUE TIMEOUT 240)\n"
  "endif()\n"
  "# Real time needs the wall clock: its own label, and a gtest skip (machine\n"
  "# too busy, tests/support/cpu_share.h) shows as a skip, not a pass.\n"
  "set_tests_properties(scenario_test.Scenario.LiveMissionAndEmergencyStopInRealTime PROPERTIES\n"
  "  LABELS \"scenario;dds;realtime\" SKIP_REGULAR_EXPRESSION \"\\\\[  SKIPPED \\\\]\")\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${serial})
