# sblimp_idl: every topic type (sblimp.idl, compiled by idlc at build time;
# generated files live in the build tree only) and the RAII layer over
# Cyclone's C API, the only code in the project that calls dds_*.
find_package(CycloneDDS 0.10 REQUIRED)

idlc_generate(TARGET sblimp_idl_types FILES sblimp.idl DEFAULT_EXTENSIBILITY appendable)

add_library(sblimp_idl STATIC
  src/domain_claim.cpp
  src/entity.cpp
  src/qos.cpp
  src/waitset.cpp
)
add_library(sblimp::idl ALIAS sblimp_idl)

# PRIVATE: the generated sblimp.c is compiled into this library once, not into
# every binary that links it. The generated header still has to reach users,
# so its directory is published here (idlc_generate's own target would only
# hand it to direct, private linkers).
target_link_libraries(sblimp_idl
  PUBLIC CycloneDDS::ddsc
  PRIVATE sblimp_idl_types sblimp_warnings)
target_include_directories(sblimp_idl PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${CMAKE_CURRENT_BINARY_DIR})
