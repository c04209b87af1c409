find_package(GTest REQUIRED)
include(GoogleTest)

# Every DDS test runs on loopback with its own domain id, so `ctest -j` never
# cross-talks and no test needs multicast.
set(SBLIMP_LOOPBACK_URI "file://${PROJECT_SOURCE_DIR}/deploy/cyclonedds/loopback.xml")

# sblimp_add_gtest(NAME <name> SOURCES <files...> LIBS <targets...>
#                  [LABELS <labels...>] [DDS_DOMAIN <id>])
# One executable per unit; each gtest case becomes one ctest entry named
# <name>.<Suite>.<Case>. DDS_DOMAIN is the base domain id handed to the test
# as SBLIMP_TEST_DOMAIN (each case adds its own offset).
#
# Labels and environment are applied after discovery, from a script ctest
# includes: gtest_discover_tests' PROPERTIES flattens list values, so
# LABELS "unit;dds" or two ENVIRONMENT entries would silently be lost.
function(sblimp_add_gtest)
  cmake_parse_arguments(T "" "NAME;DDS_DOMAIN" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main sblimp_warnings)
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  set(env "")
  if(DEFINED T_DDS_DOMAIN)
    set(env "CYCLONEDDS_URI=${SBLIMP_LOOPBACK_URI};SBLIMP_TEST_DOMAIN=${T_DDS_DOMAIN}")
  endif()
  gtest_discover_tests(${T_NAME} DISCOVERY_TIMEOUT 30 TEST_PREFIX "${T_NAME}.")
  set(props "${CMAKE_CURRENT_BINARY_DIR}/${T_NAME}_properties.cmake")
  file(WRITE ${props}
    "if(${T_NAME}_TESTS)\n"
    "  set_tests_properties(\${${T_NAME}_TESTS} PROPERTIES LABELS \"${T_LABELS}\"\n"
    "    ENVIRONMENT \"${env}\")\n"
    "endif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${props})
endfunction()

add_subdirectory(support)
add_subdirectory(common)
add_subdirectory(core)
add_subdirectory(address)
add_subdirectory(config)
if(SBLIMP_WITH_DDS)
  add_subdirectory(idl)
  add_subdirectory(agents)
endif()
add_subdirectory(bridge)
add_subdirectory(tools)
add_subdirectory(physics)
if(SBLIMP_WITH_DDS)
  add_subdirectory(scenarios)
endif()
if(SBLIMP_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
add_subdirectory(structure)
