# sblimp_physics: the Bullet world that steps swing-blimps against core's
# 3-D model. Bullet (double precision, from pkg-config: CMake's FindBullet is
# single precision only) stays PRIVATE: the public headers are Eigen and core
# only, so consumers never see Bullet's headers or its warnings.
find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)

add_library(sblimp_physics STATIC
  src/obstacles.cpp
  src/random.cpp
  src/sensors.cpp
  src/simulation.cpp
  src/swarm_check.cpp
  src/wind.cpp
  src/world.cpp
  src/world_config.cpp
)
add_library(sblimp::physics ALIAS sblimp_physics)
target_include_directories(sblimp_physics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Bullet's headers are included as system headers (imported target plus an
# explicit SYSTEM entry) so -Wconversion/-Wshadow stay quiet on code we do
# not own.
target_include_directories(sblimp_physics SYSTEM PRIVATE ${BULLET_INCLUDE_DIRS})
target_link_libraries(sblimp_physics
  PUBLIC sblimp::core sblimp::config
  PRIVATE PkgConfig::BULLET sblimp_warnings)

# sblimp-sim: the DDS shell around physics::Simulation (library, so tests
# drive it in-process, and its small main).
if(SBLIMP_WITH_DDS)
  find_package(spdlog REQUIRED)
  find_package(CLI11 REQUIRED)
  add_library(sblimp_sim STATIC sim/sim_node.cpp sim/sim_topics.cpp sim/virtual_firmware.cpp
    sim/world_guard.cpp)
  add_library(sblimp::sim ALIAS sblimp_sim)
  target_include_directories(sblimp_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/sim)
  target_link_libraries(sblimp_sim PUBLIC sblimp::physics sblimp::idl PRIVATE sblimp::common sblimp::virtual_cf sblimp::link spdlog::spdlog sblimp_warnings)
  add_executable(sblimp-sim sim/main.cpp)
  target_link_libraries(sblimp-sim PRIVATE sblimp_sim CLI11::CLI11 spdlog::spdlog sblimp_warnings)
endif()
if(SBLIMP_WITH_DDS)
  # The smallest lockstep agent: for sblimp-sim's tests and its benchmark.
  add_executable(sblimp-responder sim/responder.cpp)
  target_link_libraries(sblimp-responder PRIVATE sblimp::physics sblimp::idl CLI11::CLI11 sblimp_warnings)
endif()
