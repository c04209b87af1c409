# sblimp_virtual_cf: a virtual Crazyflie, the firmware side of CRTP, so
# software-in-the-loop tests fly a blimp through the radio protocol a real
# one speaks. VirtualCrazyflie is pure (no sockets, no clock);
# VirtualCrazyflieServer carries it over UDP as CrazySim does.
add_library(sblimp_virtual_cf STATIC
  src/virtual_crazyflie.cpp
  src/tocs.cpp
  src/server.cpp
)
add_library(sblimp::virtual_cf ALIAS sblimp_virtual_cf)
target_include_directories(sblimp_virtual_cf PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(sblimp_virtual_cf
  PUBLIC sblimp::crtp sblimp::link sblimp::core
  PRIVATE Threads::Threads sblimp_warnings)
