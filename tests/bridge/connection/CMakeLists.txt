# The connection layer against an in-memory fake Crazyflie (fake_crazyflie.h),
# in fake time; and the on-disk TOC cache.
foreach(unit connection toc)
  sblimp_add_gtest(NAME bridge_connection_${unit}_test SOURCES ${unit}_test.cpp
                   LIBS sblimp::connection)
endforeach()
