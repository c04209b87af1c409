# The patch step of the Crazyflie SITL ExternalProject (SblimpCrazyflieSitl.cmake),
# run in the unpacked firmware inside the build folder:
#   1. FreeRTOS-Kernel into vendor/FreeRTOS (the archive's submodules are empty);
#   2. the tick-type patch;
#   3. sitl_make/CMakeLists.txt without its last line, which builds CrazySim's
#      Gazebo plugin (needs Gazebo and the empty sitl_gazebo submodule);
#   4. build_info.json, which the version script reads instead of git metadata.
# Each step checks whether it is done, so a re-run (ExternalProject may repeat
# the patch step) changes nothing twice.
foreach(v SRC FREERTOS_ARCHIVE PATCH_FILE PATCH_PROGRAM)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "SblimpCrazyflieSitlPrepare: -D${v}= is required")
  endif()
endforeach()

set(rtos "${SRC}/vendor/FreeRTOS")
if(NOT EXISTS "${rtos}/tasks.c")
  set(tmp "${SRC}/vendor/_freertos_unpack")
  file(REMOVE_RECURSE "${tmp}")
  file(MAKE_DIRECTORY "${tmp}")
  file(ARCHIVE_EXTRACT INPUT "${FREERTOS_ARCHIVE}" DESTINATION "${tmp}")
  file(GLOB top LIST_DIRECTORIES true "${tmp}/*")
  list(LENGTH top n)
  if(NOT n EQUAL 1 OR NOT EXISTS "${top}/tasks.c")
    message(FATAL_ERROR "${FREERTOS_ARCHIVE}: expected one folder holding tasks.c")
  endif()
  file(REMOVE_RECURSE "${rtos}")
  file(RENAME "${top}" "${rtos}")
  file(REMOVE_RECURSE "${tmp}")
endif()

set(stamp "${SRC}/.sblimp-ticktype-patched")
if(NOT EXISTS "${stamp}")
  execute_process(COMMAND "${PATCH_PROGRAM}" -p1 --forward -i "${PATCH_FILE}"
                  WORKING_DIRECTORY "${SRC}" RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "patch -p1 < ${PATCH_FILE} failed in ${SRC}")
  endif()
  file(WRITE "${stamp}" "${PATCH_FILE}\n")
endif()

set(lists "${SRC}/sitl_make/CMakeLists.txt")
file(READ "${lists}" text)
string(REGEX REPLACE "\ninclude\\(cmake/sitl_gazebo.cmake\\)" "\n# (sblimp) include(cmake/sitl_gazebo.cmake)" edited "${text}")
if(NOT edited STREQUAL text)
  file(WRITE "${lists}" "${edited}")
endif()

if(NOT EXISTS "${SRC}/build_info.json")
  file(WRITE "${SRC}/build_info.json" "{\"tag\": \"sitl-6a4d2d00\"}\n")
endif()
