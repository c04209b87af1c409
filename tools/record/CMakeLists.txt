# sblimp_record: the recorder (every topic into SQLite), the read API a
# report uses, and the topic field descriptions (JSON, columns) that
# sblimp-cmd echo shares.
find_package(SQLite3 REQUIRED)
add_library(sblimp_record STATIC src/recorder.cpp src/record_db.cpp src/sample_json.cpp)
add_library(sblimp::record ALIAS sblimp_record)
target_include_directories(sblimp_record PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sblimp_record PUBLIC sblimp::idl PRIVATE sblimp::common SQLite::SQLite3 sblimp_warnings)

add_executable(sblimp-record main.cpp)
target_link_libraries(sblimp-record PRIVATE sblimp_record CLI11::CLI11 sblimp_warnings)
