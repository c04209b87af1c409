# sblimp_common: small helpers every layer may use, with no dependency of
# their own (no DDS, Eigen or files): the JSON string literal that every
# summary, echo and debugging tool writes.
add_library(sblimp_common STATIC src/json_string.cpp)
add_library(sblimp::common ALIAS sblimp_common)
target_include_directories(sblimp_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sblimp_common PRIVATE sblimp_warnings)
