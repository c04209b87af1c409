# The UDP transport (on loopback, against a fake peer socket);
# the Crazyradio transport against a recording fake USB device
# (fake_usb_device.h); the radio budget; OpenCrazyradio without a dongle.
foreach(unit udp_transport crazyradio radio_link radio_budget usb_device)
  sblimp_add_gtest(NAME bridge_link_${unit}_test SOURCES ${unit}_test.cpp LIBS sblimp::link)
endforeach()
# The recorded USB expectation (data/crazyradio_open.expected).
target_compile_definitions(bridge_link_crazyradio_test PRIVATE
  SBLIMP_LINK_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
