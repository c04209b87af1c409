find_package(benchmark REQUIRED)
# Figures, not pass/fail: run `make bench` (or build/release/tests/bench/sblimp-bench).
add_executable(sblimp-bench core_bench.cpp)
target_link_libraries(sblimp-bench PRIVATE sblimp::core benchmark::benchmark benchmark::benchmark_main sblimp_warnings)

# The paper's speed study end to end (`make bench` runs it too).
add_executable(sblimp-sweep-bench sweep_bench.cpp)
target_link_libraries(sblimp-sweep-bench PRIVATE sblimp_sweep benchmark::benchmark benchmark::benchmark_main sblimp_warnings)

# The Bullet world alone: real-time factor against the number of blimps.
add_executable(sblimp-physics-bench physics_bench.cpp)
target_link_libraries(sblimp-physics-bench PRIVATE sblimp::physics benchmark::benchmark benchmark::benchmark_main sblimp_warnings)

# The bridge's added latency: DDS sample in -> UDP datagram out, beside the
# DDS and UDP legs measured in the same run.
if(SBLIMP_WITH_DDS)
  add_executable(sblimp-bridge-bench bridge_bench.cpp)
  target_link_libraries(sblimp-bridge-bench PRIVATE sblimp::bridge_node sblimp::virtual_cf sblimp_warnings)
  target_compile_definitions(sblimp-bridge-bench PRIVATE
    SBLIMP_LOOPBACK_XML="${PROJECT_SOURCE_DIR}/deploy/cyclonedds/loopback.xml")
endif()
