# The architecture, checked (label `structure`, pure: no DDS, nothing of
# ours run: readelf and CMake scripts).

# sblimp_forbid_needed(TARGET <exe> FORBIDDEN <regex...>): a test that fails
# when <exe> needs (ELF NEEDED) a shared library matching any regex.
function(sblimp_forbid_needed)
  cmake_parse_arguments(F "" "TARGET" "FORBIDDEN" ${ARGN})
  string(REPLACE ";" "\\;" forbidden "${F_FORBIDDEN}")
  add_test(NAME structure_needed_${F_TARGET}
           COMMAND ${CMAKE_COMMAND} -DBINARY=$<TARGET_FILE:${F_TARGET}> -DFORBIDDEN=${forbidden}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_needed.cmake)
  set_tests_properties(structure_needed_${F_TARGET} PROPERTIES LABELS structure)
endfunction()

# The agent knows only topics and its own swarm file: no Bullet (it never
# reads the world's file), no libusb (it never opens a radio).
if(TARGET sblimp-agent)
  sblimp_forbid_needed(TARGET sblimp-agent FORBIDDEN ^libBullet ^libLinearMath ^libusb)
endif()
# The sweep is core plus what its job files need (YAML): no physics engine,
# no radio, no DDS.
sblimp_forbid_needed(TARGET sblimp-sweep FORBIDDEN ^libBullet ^libLinearMath ^libusb ^libddsc)

# The direction of every `#include "sblimp/..."`: dependencies.txt says which
# folder may include which, and why.
add_test(NAME structure_include_direction
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DDEPENDENCIES=${CMAKE_CURRENT_SOURCE_DIR}/dependencies.txt
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.cmake)
set_tests_properties(structure_include_direction PROPERTIES LABELS structure)
