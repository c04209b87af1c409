# sblimp_link: how packets reach a Crazyflie. Opening link URIs (radio:// and
# udp://, parsed by sblimp::address), the UDP transport simulated firmware
# speaks (CrazySim) and the Crazyradio transport over libusb-1.0 (radio budget arithmetic included).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)

add_library(sblimp_link STATIC
  src/udp_address.cpp src/udp_transport.cpp src/open_link.cpp
  src/usb_device.cpp src/crazyradio.cpp src/radio_link.cpp src/radio_budget.cpp)
add_library(sblimp::link ALIAS sblimp_link)
target_include_directories(sblimp_link PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# libusb is an implementation detail: only usb_device.cpp includes it.
target_link_libraries(sblimp_link PUBLIC sblimp::crtp sblimp::address PRIVATE PkgConfig::LIBUSB sblimp_warnings)
