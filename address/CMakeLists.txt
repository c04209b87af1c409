# sblimp_address: the address grammar (radio:// and udp:// link URIs). Below
# config/ and bridge/link: the swarm file parses its vehicles' addresses
# with it, the bridge opens them. No dependencies (no libusb, no Eigen).
add_library(sblimp_address STATIC src/address.cpp)
add_library(sblimp::address ALIAS sblimp_address)
target_include_directories(sblimp_address PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sblimp_address PRIVATE sblimp_warnings)
