# The virtual Crazyflie: protocol, watchdog, closed loop (core's rigid-body
# model, no Bullet), the UDP server on loopback, and "allocates nothing".
foreach(unit protocol watchdog closed_loop server)
  sblimp_add_gtest(NAME bridge_virtual_${unit}_test SOURCES ${unit}_test.cpp
    LIBS sblimp::virtual_cf)
endforeach()
sblimp_add_gtest(NAME bridge_virtual_alloc_test SOURCES alloc_test.cpp
  LIBS sblimp::virtual_cf sblimp_test_allocation_counter)
