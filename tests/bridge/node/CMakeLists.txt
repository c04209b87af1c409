# Tests of sblimp-bridge: the topic seam (unit), and software in the loop:
# one blimp flown agent -> DDS -> bridge -> UDP -> virtual Crazyflie ->
# world and back, in real time, through sblimp-launch (label "scenario",
# DDS domains 150..159, one at a time).
if(NOT SBLIMP_WITH_DDS)
  return()
endif()
sblimp_add_gtest(NAME bridge_node_topics_test SOURCES bridge_topics_test.cpp
  LIBS sblimp::bridge_node sblimp::crtp_text)

# In one process against a virtual Crazyflie on loopback (DDS 111, 155..159).
sblimp_add_gtest(NAME bridge_node_test SOURCES bridge_node_test.cpp
  LIBS sblimp::bridge_node sblimp::virtual_cf LABELS dds DDS_DOMAIN 155)

# sblimp-bridge refuses before opening anything: a radio over its budget
# (three vehicles on one Crazyradio PA at 100 Hz), an unknown vehicle.
function(bridge_cli_exit name expect regex)
  set(cmd "$<TARGET_FILE:sblimp-bridge>" ${ARGN})
  list(JOIN cmd "|" cmd)
  add_test(NAME bridge_cli.${name}
           COMMAND ${CMAKE_COMMAND} "-DCMD=${cmd}" -DEXPECT=${expect} "-DSTDERR_REGEX=${regex}"
                   -P ${PROJECT_SOURCE_DIR}/tests/bridge/crtp/expect_exit.cmake)
  set_tests_properties(bridge_cli.${name} PROPERTIES LABELS unit)
endfunction()
bridge_cli_exit(over_budget 2 "total [0-9.]+ > 450.*exceed a radio's budget"
                --swarm ${CMAKE_CURRENT_SOURCE_DIR}/three_on_one_radio.yaml --duration 0)
bridge_cli_exit(unknown_vehicle 2 "no hardware vehicle with id 9"
                --swarm ${CMAKE_CURRENT_SOURCE_DIR}/three_on_one_radio.yaml --vehicles 9)
bridge_cli_exit(bad_swarm 2 "sblimp-bridge: .*broken.yaml"
                --swarm ${CMAKE_CURRENT_SOURCE_DIR}/broken.yaml)

sblimp_add_gtest(NAME bridge_sil_test SOURCES sil_test.cpp
  LIBS sblimp_report sblimp_record sblimp_test_cpu_share LABELS "scenario;dds" DDS_DOMAIN 150)
target_compile_definitions(bridge_sil_test PRIVATE
  SBLIMP_LAUNCH_PATH="$<TARGET_FILE:sblimp-launch>"
  SBLIMP_CMD_PATH="$<TARGET_FILE:sblimp-cmd>"
  SBLIMP_SIL_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  SBLIMP_SIL_WORK="${CMAKE_CURRENT_BINARY_DIR}/runs")
add_dependencies(bridge_sil_test sblimp-launch sblimp-cmd)
set(serial "${CMAKE_CURRENT_BINARY_DIR}/bridge_sil_serial.cmake")
file(WRITE ${serial}
  "if(bridge_sil_test_TESTS)\n"
  "  set_tests_properties(\${bridge_sil_test_TESTS} PROPERTIES RUN_SERIAL TRUE TIMEOUT 240\n"
  "    LABELS \"scenario;dds;realtime\" SKIP_REGULAR_EXPRESSION \"\\\\[  SKIPPED \\\\]\")\n"
  "endif()\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${serial})
