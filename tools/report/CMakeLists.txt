# sblimp_report: scores a recording (tracking errors per vehicle against
# its FullStateSetpoint, saturation, contacts and the recovery from them,
# the swarm file's expectations), the table, summary.json and
# gnuplot plots; sblimp-report is its command line.
find_package(SQLite3 REQUIRED)
add_library(sblimp_report STATIC src/score.cpp src/summary.cpp src/verdict.cpp src/plots.cpp
            src/json.cpp src/recovery.cpp src/expectations.cpp)
add_library(sblimp::report ALIAS sblimp_report)
target_include_directories(sblimp_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(sblimp_report PUBLIC sblimp::record PRIVATE sblimp::common SQLite::SQLite3 sblimp_warnings)

add_executable(sblimp-report main.cpp)
target_link_libraries(sblimp-report PRIVATE sblimp_report CLI11::CLI11 sblimp_warnings)
