# The virtual Crazyflie: protocol, watchdog, closed loop (core's rigid-body
# model, no Bullet) and the UDP server on loopback.
foreach(unit protocol watchdog closed_loop server)
  sblimp_add_gtest(NAME bridge_virtual_${unit}_test SOURCES ${unit}_test.cpp
    LIBS sblimp::virtual_cf)
endforeach()
