# Helpers shared by test binaries.
# sblimp_test_allocation_counter: counts heap allocations (replaces the
# global operator new) for "allocates nothing" tests.
add_library(sblimp_test_allocation_counter STATIC allocation_counter.cpp)
target_include_directories(sblimp_test_allocation_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sblimp_test_allocation_counter PRIVATE sblimp_warnings)

# sblimp_test_cpu_share: how much of the machine a wall-clock test gets
# (cpu_share.h), and sblimp-cpu-share, the same for shell tests.
add_library(sblimp_test_cpu_share STATIC cpu_share.cpp)
target_include_directories(sblimp_test_cpu_share PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(sblimp_test_cpu_share PUBLIC Threads::Threads PRIVATE sblimp_warnings)
add_executable(sblimp-cpu-share cpu_share_main.cpp)
target_link_libraries(sblimp-cpu-share PRIVATE sblimp_test_cpu_share sblimp_warnings)

# sblimp-chaos: hostile samples on a run's domain (Scenario.HostilePublisherTakesNoBlimpDown).
find_package(CLI11 REQUIRED)
add_executable(sblimp-chaos chaos_main.cpp)
target_link_libraries(sblimp-chaos PRIVATE sblimp::idl CLI11::CLI11 sblimp_warnings)
