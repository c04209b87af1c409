# The connection layer against an in-memory fake Crazyflie (fake_crazyflie.h),
# in fake time; and the on-disk TOC cache.
foreach(unit connection toc)
  sblimp_add_gtest(NAME bridge_connection_${unit}_test SOURCES ${unit}_test.cpp
                   LIBS sblimp::connection)
endforeach()

# The rooms Connection is built from (TocFetcher, ParamWriter, LogBlocks,
# LinkQualityMeter), through their private headers.
sblimp_add_gtest(NAME bridge_connection_rooms_test SOURCES rooms_test.cpp LIBS sblimp::connection)
target_include_directories(bridge_connection_rooms_test PRIVATE
  ${PROJECT_SOURCE_DIR}/bridge/connection/src)
