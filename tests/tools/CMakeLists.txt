# Tests of tools/: the sweep's option handling in-process, and the binary's
# exit codes and files end to end.
sblimp_add_gtest(NAME tools_sweep_job_test SOURCES sweep_job_test.cpp LIBS sblimp_sweep)

if(SBLIMP_WITH_DDS)
  # sblimp-launch's summaries from the world's and the bridge's JSON files.
  sblimp_add_gtest(NAME tools_launch_summaries_test SOURCES launch_summaries_test.cpp
    LIBS sblimp_launch_summaries)
endif()

# sblimp-sweep end to end: bad input exits 2 and writes nothing; a good
# sweep writes its CSV, JSON and plots.
set(sweep_cli ${CMAKE_CURRENT_SOURCE_DIR}/sweep_cli_test.sh)
add_test(NAME tools_sweep_cli COMMAND bash ${sweep_cli} $<TARGET_FILE:sblimp-sweep>
         ${CMAKE_CURRENT_BINARY_DIR}/sweep_cli_work)
set_tests_properties(tools_sweep_cli PROPERTIES LABELS "tools" TIMEOUT 120)

if(SBLIMP_WITH_DDS)
  # sblimp_record in-process against writers in two vehicle partitions.
  # DDS domains: 206..210 record (172..176 overlapped agent_node's 176).
  find_package(SQLite3 REQUIRED)
  sblimp_add_gtest(NAME tools_record_test SOURCES record_test.cpp
    LIBS sblimp_record SQLite::SQLite3 LABELS "unit;dds" DDS_DOMAIN 206)
  target_compile_definitions(tools_record_test PRIVATE
    SBLIMP_RECORD_PATH="$<TARGET_FILE:sblimp-record>")
  add_dependencies(tools_record_test sblimp-record)
endif()

if(SBLIMP_WITH_DDS)
  # sblimp-cmd end to end: the binary against in-process readers and writers.
  # DDS domains: 180..188 cmd.
  sblimp_add_gtest(NAME tools_cmd_test SOURCES cmd_test.cpp
    LIBS sblimp::mission_topic LABELS "unit;dds" DDS_DOMAIN 180)
  target_compile_definitions(tools_cmd_test PRIVATE SBLIMP_CMD_PATH="$<TARGET_FILE:sblimp-cmd>")
  add_dependencies(tools_cmd_test sblimp-cmd)
endif()

if(SBLIMP_WITH_DDS)
  # sblimp_report on recordings made in-process with known errors, and
  # sblimp-report's exit codes and files. DDS domains: 220..224 report.
  sblimp_add_gtest(NAME tools_report_test SOURCES report_test.cpp
    LIBS sblimp_report sblimp_record SQLite::SQLite3 LABELS "unit;dds" DDS_DOMAIN 220)
  target_compile_definitions(tools_report_test PRIVATE
    SBLIMP_REPORT_PATH="$<TARGET_FILE:sblimp-report>")
  add_dependencies(tools_report_test sblimp-report)
  # The recovery scorer and the expectations (and their JUnit XML) on
  # recordings written row by row into the recorder's schema, and
  # sblimp-report's --junit. DDS domain 226 (the schema's recorder only).
  sblimp_add_gtest(NAME tools_recovery_test SOURCES recovery_test.cpp expectations_test.cpp
    LIBS sblimp_report sblimp_record SQLite::SQLite3 LABELS "unit;dds" DDS_DOMAIN 226)
  target_compile_definitions(tools_recovery_test PRIVATE
    SBLIMP_REPORT_PATH="$<TARGET_FILE:sblimp-report>"
    SBLIMP_JUNIT_CHECK="${CMAKE_CURRENT_SOURCE_DIR}/junit_check.py")
  add_dependencies(tools_recovery_test sblimp-report)
endif()

if(SBLIMP_WITH_DDS)
  # sblimp-launch as processes: a SIGKILLed launcher leaves no child behind
  # and a closed recording; one run per domain; the swarm file's
  # expectations and --junit. DDS domains 200..202 and 194.
  sblimp_add_gtest(NAME tools_launch_test SOURCES launch_test.cpp
    LIBS sblimp_record LABELS "scenario;dds" DDS_DOMAIN 200)
  target_compile_definitions(tools_launch_test PRIVATE
    SBLIMP_LAUNCH_PATH="$<TARGET_FILE:sblimp-launch>"
    SBLIMP_SIM_PATH="$<TARGET_FILE:sblimp-sim>"
    SBLIMP_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/tests/scenarios"
    SBLIMP_SWARMS_DIR="${PROJECT_SOURCE_DIR}/deploy/swarms"
    SBLIMP_LAUNCH_TEST_WORK="${CMAKE_CURRENT_BINARY_DIR}/launch_runs"
    SBLIMP_JUNIT_CHECK="${CMAKE_CURRENT_SOURCE_DIR}/junit_check.py"
    SBLIMP_LOOPBACK_XML="${PROJECT_SOURCE_DIR}/deploy/cyclonedds/loopback.xml")
  add_dependencies(tools_launch_test sblimp-launch sblimp-sim)
  # Several lockstep processes per case: one at a time on a busy machine.
  set(launch_serial "${CMAKE_CURRENT_BINARY_DIR}/launch_serial.cmake")
  file(WRITE ${launch_serial}
    "if(tools_launch_test_TESTS)\n"
    "  set_tests_properties(\${tools_launch_test_TESTS} PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)\n"
    "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${launch_serial})
endif()

if(SBLIMP_WITH_DDS)
  # sblimp-launch refuses a swarm that does not fit its world: exit 2 and
  # the message, before it claims a domain or starts a child.
  set(misfit ${PROJECT_SOURCE_DIR}/tests/physics/sim/misfit)
  function(launch_refuses name file regex)
    add_test(NAME tools_launch_refuses.${name}
             COMMAND ${CMAKE_COMMAND}
                     "-DCMD=$<TARGET_FILE:sblimp-launch>|${misfit}/${file}|--headless|--domain|198|--out|${CMAKE_CURRENT_BINARY_DIR}/misfit_run"
                     -DEXPECT=2 "-DSTDERR_REGEX=${regex}"
                     -P ${PROJECT_SOURCE_DIR}/tests/bridge/crtp/expect_exit.cmake)
    set_tests_properties(tools_launch_refuses.${name} PROPERTIES LABELS unit)
  endfunction()
  launch_refuses(overlapping_starts overlapping_starts.yaml
    "^sblimp-launch: .*overlapping_starts.yaml:9:20: vehicles\\[1\\]\\.start\\.p_W_m: its balloon .* is not clear of vehicle 1's")
  launch_refuses(outside_room outside_room.yaml
    "outside_room.yaml:7:20: vehicles\\[0\\]\\.start\\.p_W_m: x = 9999 m is outside \\[-5, 5\\] m: outside the room of world room")
endif()
