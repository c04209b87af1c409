# sblimp_config: reading config files strictly (YAML with file:line:key
# errors), shared by every shell that loads worlds and swarms.
find_package(yaml-cpp REQUIRED)
add_library(sblimp_config STATIC src/strict_yaml.cpp src/swarm_config.cpp)
add_library(sblimp::config ALIAS sblimp_config)
target_include_directories(sblimp_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sblimp_config PUBLIC sblimp::core sblimp::address yaml-cpp PRIVATE sblimp_warnings)
