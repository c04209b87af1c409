# Standalone libFuzzer build of the config loaders' targets
# (../swarm_config_fuzz.cpp, ../world_config_fuzz.cpp), independent of the
# rest of sblimp's build so it needs only clang and the loaders' sources:
#   cmake -S tests/config/fuzz -B build/fuzz-config -G Ninja -DCMAKE_CXX_COMPILER=clang++-14
#   cmake --build build/fuzz-config && build/fuzz-config/swarm_config_fuzz -max_total_time=60
# run.sh does exactly that (CI calls it from .ci/run).
cmake_minimum_required(VERSION 3.25)
project(sblimp_config_fuzz LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "libFuzzer needs clang; configure with -DCMAKE_CXX_COMPILER=clang++-14")
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)

get_filename_component(SBLIMP_ROOT ${CMAKE_CURRENT_LIST_DIR}/../../.. ABSOLUTE)
# Every source of the libraries the loaders stand on (core, config, physics)
# and the address grammar the swarm loader calls, globbed so a file added to one
# of them is fuzzed without editing this list. yaml-cpp and Bullet are the
# system's (not instrumented: coverage guides through our code only).
file(GLOB loader_sources CONFIGURE_DEPENDS
  ${SBLIMP_ROOT}/core/src/*.cpp ${SBLIMP_ROOT}/config/src/*.cpp ${SBLIMP_ROOT}/physics/src/*.cpp
  ${SBLIMP_ROOT}/address/src/*.cpp)

set(sanitizers -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
add_library(sblimp_loaders_fuzz STATIC ${loader_sources})
target_include_directories(sblimp_loaders_fuzz PUBLIC
  ${SBLIMP_ROOT}/core/include ${SBLIMP_ROOT}/config/include ${SBLIMP_ROOT}/physics/include
  ${SBLIMP_ROOT}/address/include)
target_include_directories(sblimp_loaders_fuzz SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
target_link_libraries(sblimp_loaders_fuzz PUBLIC Eigen3::Eigen yaml-cpp PkgConfig::BULLET)
target_compile_options(sblimp_loaders_fuzz PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                       -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

foreach(target swarm_config_fuzz world_config_fuzz)
  add_executable(${target} ${CMAKE_CURRENT_LIST_DIR}/../${target}.cpp)
  target_link_libraries(${target} PRIVATE sblimp_loaders_fuzz)
  target_compile_options(${target} PRIVATE ${sanitizers} -fno-omit-frame-pointer
                         -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Werror)
  target_link_options(${target} PRIVATE ${sanitizers})
endforeach()
