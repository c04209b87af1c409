# The virtual Crazyflie: protocol, watchdog, closed loop (core's rigid-body
# model, no Bullet), the UDP server on loopback, and "allocates nothing".
foreach(unit protocol watchdog closed_loop server)
  sblimp_add_gtest(NAME bridge_virtual_${unit}_test SOURCES ${unit}_test.cpp
    LIBS sblimp::virtual_cf)
endforeach()
sblimp_add_gtest(NAME bridge_virtual_alloc_test SOURCES alloc_test.cpp
  LIBS sblimp::virtual_cf sblimp_test_allocation_counter)
# End to end with the bridge's connection layer, when it is part of the build.
if(TARGET sblimp::connection)
  sblimp_add_gtest(NAME bridge_virtual_connection_test SOURCES connection_test.cpp
    LIBS sblimp::virtual_cf sblimp::connection)
endif()
