# sblimp_core: the paper's model, allocation, controllers, trajectories and
# supervisor. Eigen only: no DDS, Bullet, logging, clock, threads or files.
add_library(sblimp_core STATIC
  src/params.cpp
  src/allocation.cpp
  src/planar_model.cpp
  src/planar_flight.cpp
  src/planar_sweep.cpp
  src/rigid_body_model.cpp
  src/controller.cpp
  src/trajectory.cpp
  src/supervisor.cpp
  src/estimator.cpp
  src/flight_computer.cpp
  src/input_clock.cpp
  src/onboard.cpp
)
add_library(sblimp::core ALIAS sblimp_core)
target_include_directories(sblimp_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sblimp_core PUBLIC Eigen3::Eigen PRIVATE sblimp_warnings)
