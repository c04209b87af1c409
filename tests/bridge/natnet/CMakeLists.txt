# Tests of bridge/natnet: one executable per unit, each linking only
# sblimp::natnet (or sblimp::natnet_udp for the sockets); the sblimp-mocap
# CLI (decode's JSON and exit codes, run's exit codes); run over DDS; and,
# with clang, a libFuzzer target over every decoder entry point.
#
# frames/*.hex are datagrams written by hand from docs/natnet.md, one byte per
# annotated field: the unit tests load them, the CLI tests feed them to
# sblimp-mocap, the fuzzer starts from them.
set(NATNET_FRAMES_DIR ${CMAKE_CURRENT_SOURCE_DIR}/frames)

foreach(unit version frame_decoder server_info frame_convert replay json hex router)
  sblimp_add_gtest(NAME natnet_${unit}_test SOURCES ${unit}_test.cpp LIBS sblimp::natnet)
  target_compile_definitions(natnet_${unit}_test
    PRIVATE SBLIMP_NATNET_FRAMES_DIR="${NATNET_FRAMES_DIR}")
endforeach()

# The NatNet client's sockets on loopback (unicast to 127.0.0.1, ephemeral
# ports, so parallel runs never collide).
sblimp_add_gtest(NAME natnet_receiver_test SOURCES receiver_test.cpp LIBS sblimp::natnet_udp)

# --- sblimp-mocap run over DDS -----------------------------------------------
# The binary against in-process readers in each vehicle partition: a replay
# CSV, and datagrams sent to it on 127.0.0.1. Label "dds" (not unit: the
# ASan run skips it), one at a time (processes and timing). DDS domains
# 230..232 (232 is Cyclone's largest).
if(SBLIMP_WITH_DDS)
  sblimp_add_gtest(NAME natnet_mocap_run_test SOURCES mocap_run_test.cpp
    LIBS sblimp::idl LABELS "dds" DDS_DOMAIN 230)
  set(mocap_run_work ${CMAKE_CURRENT_BINARY_DIR}/mocap_run_work)
  file(MAKE_DIRECTORY ${mocap_run_work})
  target_compile_definitions(natnet_mocap_run_test PRIVATE
    SBLIMP_MOCAP_PATH="$<TARGET_FILE:sblimp-mocap>"
    SBLIMP_NATNET_SWARMS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/swarms"
    SBLIMP_NATNET_WORK_DIR="${mocap_run_work}")
  add_dependencies(natnet_mocap_run_test sblimp-mocap)
  set(serial "${CMAKE_CURRENT_BINARY_DIR}/natnet_mocap_run_serial.cmake")
  file(WRITE ${serial}
    "if(natnet_mocap_run_test_TESTS)\n"
    "  set_tests_properties(\${natnet_mocap_run_test_TESTS} PROPERTIES RUN_SERIAL TRUE TIMEOUT 120)\n"
    "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${serial})
endif()

# --- sblimp-mocap decode ----------------------------------------------------
# natnet_cli_test(<name> EXIT <code> ARGS <args...> [HEX_FILE <f> HEX_VIA <how>]
#                 [HEX <hex>] [STDOUT <regex>] [STDERR <regex>])
function(natnet_cli_test name)
  cmake_parse_arguments(C "" "EXIT;HEX_FILE;HEX_VIA;HEX;STDOUT;STDERR" "ARGS" ${ARGN})
  string(REPLACE ";" "|" args "${C_ARGS}")
  set(defs -DCLI=$<TARGET_FILE:sblimp-mocap> -DARGS=${args} -DEXPECT_EXIT=${C_EXIT})
  if(C_HEX_FILE)
    list(APPEND defs -DHEX_FILE=${NATNET_FRAMES_DIR}/${C_HEX_FILE} -DHEX_VIA=${C_HEX_VIA})
  endif()
  if(C_HEX)
    list(APPEND defs -DHEX=${C_HEX})
  endif()
  if(C_STDOUT)
    list(APPEND defs -DSTDOUT_REGEX=${C_STDOUT})
  endif()
  if(C_STDERR)
    list(APPEND defs -DSTDERR_REGEX=${C_STDERR})
  endif()
  add_test(NAME natnet_cli.${name}
    COMMAND ${CMAKE_COMMAND} ${defs} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_cli.cmake)
  set_tests_properties(natnet_cli.${name} PROPERTIES LABELS "unit;cli")
endfunction()

# One hand-written frame per supported version, each passed a different way.
natnet_cli_test(decode_v30_json EXIT 0 ARGS decode --natnet 3.0
  HEX_FILE natnet30_one_body.hex HEX_VIA bytes
  STDOUT [=[^{"natnet":"3\.0\.0\.0","frame_number":42,"timestamp_s":1\.5,.*"rigid_bodies":\[{"id":1,"p_m":\[1,2,0\.5\],"q_wxyz":\[1,0,0,0\],"tracking_valid":true,"mean_error_m":0\.001,"issue":"none"}\]}]=])
natnet_cli_test(decode_v31_json EXIT 0 ARGS decode --natnet 3.1
  HEX_FILE natnet31_two_bodies.hex HEX_VIA stdin
  STDOUT [=["frame_number":7,.*"recording":true.*"marker_sets":1,.*"labeled_markers":1,.*{"id":3,"p_m":\[-1,0\.25,3\],"q_wxyz":\[0\.70710677,0,0\.70710677,0\],"tracking_valid":true.*{"id":4,.*"tracking_valid":false]=])
natnet_cli_test(decode_v40_json EXIT 0 ARGS decode --natnet 4.0
  HEX_FILE natnet40_skeleton_forceplate.hex HEX_VIA stream
  STDOUT [=["frame_number":1000,"timestamp_s":100\.125,.*"rigid_bodies":1,"skeletons":1,.*"force_plates":1,.*"rigid_bodies":\[{"id":10,"p_m":\[1\.25,-0\.5,2\]]=])
natnet_cli_test(decode_v41_json_world_and_latency EXIT 0
  ARGS decode --natnet 4.1 --up-axis y --clock-hz 1000
  HEX_FILE natnet41_asset.hex HEX_VIA bytes
  STDOUT [=["natnet":"4\.1\.0\.0","frame_number":99,.*"latency":{"software_s":1,"system_s":2},"precision_timestamp":{"s":305419896,.*"assets":1,.*{"id":7,"p_m":\[0\.5,1,3\],.*"p_W_m":\[0\.5,-3,1\]]=])
natnet_cli_test(decode_v43_uses_the_41_layout EXIT 0 ARGS decode --natnet 4.3.0.0
  HEX_FILE natnet41_asset.hex HEX_VIA stdin STDOUT [=["natnet":"4\.3\.0\.0","frame_number":99]=])
natnet_cli_test(decode_server_info EXIT 0 ARGS decode --natnet 4.1
  HEX_FILE serverinfo_motive31.hex HEX_VIA stdin
  STDOUT [=[{"message":"server_info","application":"Motive","application_version":"3\.1\.0\.0","natnet":"4\.1\.0\.0","frame_layout":"4\.1\+","clock_frequency_hz":10000000]=])

# Malformed packets: exit 2 and a reason on stderr.
natnet_cli_test(decode_v41_frame_as_40_fails EXIT 2 ARGS decode --natnet 4.0
  HEX_FILE natnet41_asset.hex HEX_VIA stdin STDERR "error: .* at byte [0-9]+: ")
natnet_cli_test(decode_v30_frame_as_41_fails EXIT 2 ARGS decode --natnet 4.1
  HEX_FILE natnet30_one_body.hex HEX_VIA stdin STDERR "error: .* at byte [0-9]+: ")
natnet_cli_test(decode_truncated_fails EXIT 2 ARGS decode --natnet 3.0 HEX "070074002a000000"
  STDERR "header\\.payload_bytes at byte 2: truncated \\(value 116\\)")
natnet_cli_test(decode_payload_cut_fails EXIT 2 ARGS decode --natnet 3.0 HEX "070004002a000000"
  STDERR "marker_sets\\.count at byte 8: truncated")
natnet_cli_test(decode_absurd_count_fails EXIT 2 ARGS decode --natnet 3.0
  HEX "07000c002a00000000000000ffffff7f"
  STDERR "unlabeled_markers\\.count at byte 12: count exceeds the bytes left \\(value 2147483647\\)")
natnet_cli_test(decode_header_only_fails EXIT 2 ARGS decode --natnet 3.0 HEX "0700"
  STDERR "header at byte 0: truncated")
natnet_cli_test(decode_other_message_fails EXIT 2 ARGS decode --natnet 3.0 HEX "0a000000"
  STDERR "message id 10")
natnet_cli_test(decode_bad_hex_fails EXIT 2 ARGS decode --natnet 3.0 HEX "07zz"
  STDERR "HEX, character 3: not a hex digit: .z.")
natnet_cli_test(decode_odd_hex_fails EXIT 2 ARGS decode --natnet 3.0 HEX "070"
  STDERR "odd number of hex digits")

# Bad arguments: exit 2 too.
natnet_cli_test(no_subcommand_fails EXIT 2 ARGS "" STDERR "subcommand")
natnet_cli_test(unknown_subcommand_fails EXIT 2 ARGS run)
natnet_cli_test(decode_without_version_fails EXIT 2 ARGS decode HEX "07000000"
  STDERR "--natnet is required")
natnet_cli_test(decode_without_hex_fails EXIT 2 ARGS decode --natnet 4.1 STDERR "hex is required")
natnet_cli_test(decode_bad_version_fails EXIT 2 ARGS decode --natnet 4 HEX "07000000"
  STDERR "is not MAJOR\\.MINOR")
natnet_cli_test(decode_unsupported_version_fails EXIT 2 ARGS decode --natnet 2.9 HEX "07000000"
  STDERR "not supported")
natnet_cli_test(decode_bad_up_axis_fails EXIT 2 ARGS decode --natnet 4.1 --up-axis x
  HEX "07000000" STDERR "--up-axis must be y or z")
natnet_cli_test(decode_negative_clock_fails EXIT 2 ARGS decode --natnet 4.1 --clock-hz -5
  HEX "07000000" STDERR "--clock-hz must be a positive integer")
natnet_cli_test(decode_zero_clock_fails EXIT 2 ARGS decode --natnet 4.1 --clock-hz 0
  HEX "07000000" STDERR "--clock-hz must be a positive integer")
natnet_cli_test(help_succeeds EXIT 0 ARGS decode --help STDOUT "--natnet")

# --- sblimp-mocap run: bad arguments and swarm files exit 2 (before any DDS)
if(SBLIMP_WITH_DDS)
  set(two_real ${CMAKE_CURRENT_SOURCE_DIR}/swarms/two_real_one_sim.yaml)
  natnet_cli_test(run_without_swarm_fails EXIT 2 ARGS run --replay x.csv
    STDERR "--swarm is required")
  natnet_cli_test(run_missing_swarm_file_fails EXIT 2 ARGS run --swarm /nonexistent.yaml
    --replay x.csv STDERR "nonexistent\\.yaml")
  natnet_cli_test(run_no_real_vehicle_fails EXIT 2
    ARGS run --swarm ${PROJECT_SOURCE_DIR}/deploy/swarms/empty_one.yaml --natnet-version 4.1
    STDERR "no real vehicle")
  natnet_cli_test(run_duplicate_rigid_body_fails EXIT 2
    ARGS run --swarm ${CMAKE_CURRENT_SOURCE_DIR}/swarms/duplicate_rigid_body.yaml
    --natnet-version 4.1 STDERR "rigid body 4 is mapped to vehicles 1 and 4")
  natnet_cli_test(run_live_without_version_fails EXIT 2 ARGS run --swarm ${two_real}
    STDERR "needs --natnet-version, or --server")
  natnet_cli_test(run_unsupported_version_fails EXIT 2 ARGS run --swarm ${two_real}
    --natnet-version 2.9 STDERR "not supported")
  natnet_cli_test(run_bad_rate_fails EXIT 2 ARGS run --swarm ${two_real} --replay x.csv
    --rate-hz 5000 STDERR "--rate-hz must be in")
  natnet_cli_test(run_rate_without_replay_fails EXIT 2 ARGS run --swarm ${two_real}
    --natnet-version 4.1 --rate-hz 100 STDERR "--rate-hz needs --replay")
  natnet_cli_test(run_bad_replay_fails EXIT 2 ARGS run --swarm ${two_real}
    --replay ${PROJECT_SOURCE_DIR}/README.md STDERR "README\\.md: line 1")
  natnet_cli_test(run_bad_multicast_group_fails EXIT 2 ARGS run --swarm ${two_real}
    --natnet-version 4.1 --multicast 10.1.2.3 STDERR "not an IPv4 multicast address")
  natnet_cli_test(run_bad_mode_fails EXIT 2 ARGS run --swarm ${two_real} --natnet-version 4.1
    --mode fast STDERR "--mode must be realtime or lockstep")
  natnet_cli_test(run_bad_up_axis_fails EXIT 2 ARGS run --swarm ${two_real} --natnet-version 4.1
    --up-axis x STDERR "--up-axis must be y or z")
  natnet_cli_test(run_help_succeeds EXIT 0 ARGS run --help STDOUT "--wait-readers")
endif()

# The same JSON check straight on the binary, with ctest's own regex.
file(READ ${NATNET_FRAMES_DIR}/natnet30_one_body.hex natnet30_text)
string(REGEX REPLACE "#[^\n]*" "" natnet30_text "${natnet30_text}")
string(REGEX REPLACE "[ \t\r\n]+" "" natnet30_hex "${natnet30_text}")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${NATNET_FRAMES_DIR}/natnet30_one_body.hex)
add_test(NAME natnet_cli.decode_v30_pass_regex
  COMMAND sblimp-mocap decode --natnet 3.0 ${natnet30_hex})
set_tests_properties(natnet_cli.decode_v30_pass_regex PROPERTIES LABELS "unit;cli"
  PASS_REGULAR_EXPRESSION [=["frame_number":42,.*"id":1,"p_m":\[1,2,0\.5\],"q_wxyz":\[1,0,0,0\],"tracking_valid":true]=])
add_test(NAME natnet_cli.decode_cut_will_fail
  COMMAND sblimp-mocap decode --natnet 3.0 070074002a)
set_tests_properties(natnet_cli.decode_cut_will_fail PROPERTIES LABELS "unit;cli" WILL_FAIL TRUE)

# --- libFuzzer (clang only) -------------------------------------------------
# The library's sources are compiled into the fuzzer so they carry coverage
# instrumentation. Seeds: the hand-written frames (as hex text, mode '3') and
# a replay CSV (mode '4'); see natnet_fuzz.cpp. natnet_fuzz.smoke is a short
# run for CI; fuzz for real with natnet_fuzz -max_total_time=600 <corpus> <seeds>.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  get_target_property(natnet_sources sblimp_natnet SOURCES)
  get_target_property(natnet_dir sblimp_natnet SOURCE_DIR)
  list(TRANSFORM natnet_sources PREPEND "${natnet_dir}/")
  add_executable(natnet_fuzz natnet_fuzz.cpp ${natnet_sources})
  target_include_directories(natnet_fuzz PRIVATE ${natnet_dir}/include ${natnet_dir}/src)
  target_link_libraries(natnet_fuzz PRIVATE Eigen3::Eigen sblimp_warnings)
  target_compile_options(natnet_fuzz PRIVATE
    -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
  target_link_options(natnet_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)

  set(seeds ${CMAKE_CURRENT_BINARY_DIR}/natnet_fuzz_seeds)
  file(MAKE_DIRECTORY ${seeds})
  file(GLOB hex_frames CONFIGURE_DEPENDS ${NATNET_FRAMES_DIR}/*.hex)
  foreach(hex_frame IN LISTS hex_frames)
    get_filename_component(seed_name ${hex_frame} NAME_WE)
    file(READ ${hex_frame} seed_text)
    file(WRITE ${seeds}/${seed_name} "3${seed_text}")
  endforeach()
  file(WRITE ${seeds}/replay_csv
    "4t_s,rigid_body_id,x,y,z,qw,qx,qy,qz,tracking_valid\n0,1,1,2,3,1,0,0,0,1\n0.01,1,1,2,3,0,0,0,1,1\n")
  # New inputs go to the first directory, so the seeds stay as written.
  set(corpus ${CMAKE_CURRENT_BINARY_DIR}/natnet_fuzz_corpus)
  file(MAKE_DIRECTORY ${corpus})
  add_test(NAME natnet_fuzz.smoke
    COMMAND natnet_fuzz -runs=200000 -max_len=8192 ${corpus} ${seeds})
  set_tests_properties(natnet_fuzz.smoke PROPERTIES LABELS "fuzz")
endif()
