# The bridge against the real Crazyflie firmware (SITL), behind a stand-in for
# CrazySim's plugin. The firmware is an external dependency found at configure
# time (cmake/SblimpCrazyflieSitl.cmake); without it these tests skip, saying
# why. Label "sitl"; each test runs its own firmware process (about half a
# core at the 1 kHz IMU feed), so they run one at a time.
include(SblimpCrazyflieSitl)

sblimp_add_gtest(NAME bridge_sitl_test SOURCES sitl_test.cpp sitl_plugin.cpp
  LIBS sblimp::connection sblimp::crtp sblimp::link sblimp_test_cpu_share LABELS "sitl;realtime"
  DDS_DOMAIN 160)
target_include_directories(bridge_sitl_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(bridge_sitl_test PRIVATE
  SBLIMP_CF_SITL_BINARY="${SBLIMP_CF_SITL_BINARY}"
  SBLIMP_CF_SITL_MISSING="${SBLIMP_CF_SITL_MISSING}"
  SBLIMP_SITL_WORK="${CMAKE_CURRENT_BINARY_DIR}/work")
# The whole real-vehicle chain (mocap, agent, bridge processes) needs DDS:
# DDS domain 160 (160..169 belong to these tests).
if(SBLIMP_WITH_DDS)
  target_compile_definitions(bridge_sitl_test PRIVATE SBLIMP_SITL_CHAIN=1 SBLIMP_SITL_DOMAIN=160
    SBLIMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SBLIMP_BRIDGE_PATH="$<TARGET_FILE:sblimp-bridge>"
    SBLIMP_AGENT_PATH="$<TARGET_FILE:sblimp-agent>"
    SBLIMP_MOCAP_PATH="$<TARGET_FILE:sblimp-mocap>"
    SBLIMP_CMD_PATH="$<TARGET_FILE:sblimp-cmd>")
  add_dependencies(bridge_sitl_test sblimp-bridge sblimp-agent sblimp-mocap sblimp-cmd)
endif()
if(TARGET crazyflie_sitl)
  add_dependencies(bridge_sitl_test crazyflie_sitl)
endif()
set(serial "${CMAKE_CURRENT_BINARY_DIR}/bridge_sitl_serial.cmake")
file(WRITE ${serial}
  "if(bridge_sitl_test_TESTS)\n"
  "  set_tests_properties(\${bridge_sitl_test_TESTS} PROPERTIES RUN_SERIAL TRUE TIMEOUT 180\n"
  "    SKIP_REGULAR_EXPRESSION \"\\\\[  SKIPPED \\\\]\")\n"
  "endif()\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${serial})
