# sblimp_link: how packets reach a Crazyflie. Link URIs (radio:// and
# udp://) and the UDP transport simulated firmware speaks (CrazySim). The
# Crazyradio (libusb) transport comes next.
add_library(sblimp_link STATIC src/uri.cpp src/udp_transport.cpp src/open_link.cpp)
add_library(sblimp::link ALIAS sblimp_link)
target_include_directories(sblimp_link PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sblimp_link PUBLIC sblimp::crtp PRIVATE sblimp_warnings)
