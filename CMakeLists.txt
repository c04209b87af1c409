cmake_minimum_required(VERSION 3.25)
# C is required: idlc generates .c files, which CMake skips silently without it.
project(sblimp VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SblimpBuildOptions)

option(SBLIMP_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SBLIMP_BUILD_BENCHMARKS "Build tests/bench (Google Benchmark)" ON)
option(SBLIMP_WITH_DDS "Build idl/ and everything that speaks DDS" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_subdirectory(common)
add_subdirectory(core)
add_subdirectory(address)
add_subdirectory(config)
if(SBLIMP_WITH_DDS)
  add_subdirectory(idl)
  add_subdirectory(agents)
endif()
add_subdirectory(tools)
add_subdirectory(bridge)
add_subdirectory(physics)

if(SBLIMP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
