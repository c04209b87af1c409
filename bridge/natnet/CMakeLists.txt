# sblimp_natnet: the OptiTrack NatNet 3.0-4.1+ decoder (frames and server
# info), the mocap -> world frame conversion, the CSV replay source, the
# router (rigid bodies -> vehicles, host-clock stamps) and the JSON/hex
# helpers of the debugging tool. No DDS, no sockets, no threads.
add_library(sblimp_natnet STATIC
  src/version.cpp
  src/status.cpp
  src/frame.cpp
  src/frame_decoder.cpp
  src/server_info.cpp
  src/frame_convert.cpp
  src/replay_csv.cpp
  src/router.cpp
  src/json.cpp
  src/hex.cpp
)
add_library(sblimp::natnet ALIAS sblimp_natnet)
target_include_directories(sblimp_natnet
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(sblimp_natnet PUBLIC Eigen3::Eigen PRIVATE sblimp::common sblimp_warnings)

# sblimp_natnet_udp: the NatNet client's sockets (POSIX UDP, multicast or
# unicast, the command port), kept out of sblimp_natnet so the decoder and
# its fuzzer stay free of sockets.
add_library(sblimp_natnet_udp STATIC src/receiver.cpp)
add_library(sblimp::natnet_udp ALIAS sblimp_natnet_udp)
target_link_libraries(sblimp_natnet_udp PUBLIC sblimp::natnet PRIVATE sblimp_warnings)

# sblimp-mocap: `decode` prints one datagram as JSON (the decoder's test
# surface and a Motive setup aid). `run` streams NatNet (or a replay) to
# DDS; it alone needs the idl library, so without DDS the tool has decode.
find_package(CLI11 REQUIRED)
add_executable(sblimp-mocap tools/sblimp_mocap.cpp)
target_link_libraries(sblimp-mocap PRIVATE sblimp::natnet CLI11::CLI11 sblimp_warnings)
if(SBLIMP_WITH_DDS)
  target_sources(sblimp-mocap PRIVATE tools/mocap_run.cpp tools/mocap_topics.cpp)
  target_compile_definitions(sblimp-mocap PRIVATE SBLIMP_MOCAP_WITH_RUN)
  target_link_libraries(sblimp-mocap PRIVATE sblimp::natnet_udp sblimp::config sblimp::idl)
endif()
