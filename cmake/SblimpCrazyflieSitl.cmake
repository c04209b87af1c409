# The real Crazyflie firmware, built natively as software in the loop (SITL),
# for the tests that check the bridge against it (tests/bridge/sitl).
#
# An external dependency, never code of this project: found at configure time
# as archives (the firmware fork CrazySim uses, branch sitl-release at
# 6a4d2d006ba3, and the FreeRTOS-Kernel V10.4.1 its vendor/FreeRTOS submodule
# pins), unpacked and patched in the BUILD folder (the build writes version.c
# into its source tree, so it never builds where the archives are), then built
# as an ExternalProject. The result is the `cf2` program; its path is
# SBLIMP_CF_SITL_BINARY ("" when the firmware is absent: its tests then skip,
# saying why).
#
# Options (cache variables):
#   SBLIMP_CF_SITL              ON (default) to build it when the archives are found
#   SBLIMP_CF_SITL_DIR          folder holding the three files below; default
#                               ../shared/vendor beside the source tree, when present
#   SBLIMP_CF_SITL_ARCHIVE      crazyflie-firmware-sitl-6a4d2d00.tar.xz (empty: in the folder)
#   SBLIMP_CF_FREERTOS_ARCHIVE  FreeRTOS-Kernel-V10.4.1.tar.xz (empty: in the folder)
#   SBLIMP_CF_SITL_PATCH        crazyflie-firmware-sitl-ticktype.patch (empty: in the folder; one line:
#                               stabilizer.c's lastWakeTime is TickType_t, else the
#                               POSIX port's 64-bit ticks starve every other task)
# Needs `python` (Debian: python-is-python3) and `patch`; deploy/install-deps.sh
# installs both.

option(SBLIMP_CF_SITL "Build the Crazyflie SITL firmware for tests/bridge/sitl when its archives are found" ON)

set(_cf_default_dir "")
get_filename_component(_cf_shared_vendor "${PROJECT_SOURCE_DIR}/../shared/vendor" ABSOLUTE)
if(IS_DIRECTORY "${_cf_shared_vendor}")
  set(_cf_default_dir "${_cf_shared_vendor}")
endif()
set(SBLIMP_CF_SITL_DIR "${_cf_default_dir}" CACHE PATH
    "Folder with the Crazyflie SITL firmware archives (empty: none)")
set(SBLIMP_CF_SITL_ARCHIVE "" CACHE FILEPATH
    "Crazyflie firmware (CrazySim's sitl-release fork) source archive (empty: the one in SBLIMP_CF_SITL_DIR)")
set(SBLIMP_CF_FREERTOS_ARCHIVE "" CACHE FILEPATH
    "FreeRTOS-Kernel source archive for the firmware's vendor/FreeRTOS (empty: the one in SBLIMP_CF_SITL_DIR)")
set(SBLIMP_CF_SITL_PATCH "" CACHE FILEPATH
    "Patch applied to the firmware, the POSIX port's tick type (empty: the one in SBLIMP_CF_SITL_DIR)")
# An empty file option means "the file of that name in SBLIMP_CF_SITL_DIR".
function(_sblimp_cf_file out option default_name)
  if(${option})
    set(${out} "${${option}}" PARENT_SCOPE)
  elseif(SBLIMP_CF_SITL_DIR)
    set(${out} "${SBLIMP_CF_SITL_DIR}/${default_name}" PARENT_SCOPE)
  else()
    set(${out} "" PARENT_SCOPE)
  endif()
endfunction()
_sblimp_cf_file(_cf_archive SBLIMP_CF_SITL_ARCHIVE crazyflie-firmware-sitl-6a4d2d00.tar.xz)
_sblimp_cf_file(_cf_freertos SBLIMP_CF_FREERTOS_ARCHIVE FreeRTOS-Kernel-V10.4.1.tar.xz)
_sblimp_cf_file(_cf_patch SBLIMP_CF_SITL_PATCH crazyflie-firmware-sitl-ticktype.patch)

set(SBLIMP_CF_SITL_BINARY "")
set(SBLIMP_CF_SITL_MISSING "")
if(NOT SBLIMP_CF_SITL)
  set(SBLIMP_CF_SITL_MISSING "SBLIMP_CF_SITL is OFF")
elseif(NOT _cf_archive OR NOT EXISTS "${_cf_archive}" OR NOT _cf_freertos
       OR NOT EXISTS "${_cf_freertos}" OR NOT _cf_patch OR NOT EXISTS "${_cf_patch}")
  set(SBLIMP_CF_SITL_MISSING
      "its archives were not found (SBLIMP_CF_SITL_DIR='${SBLIMP_CF_SITL_DIR}'; set it, or SBLIMP_CF_SITL_ARCHIVE, SBLIMP_CF_FREERTOS_ARCHIVE and SBLIMP_CF_SITL_PATCH)")
else()
  find_program(SBLIMP_CF_PYTHON NAMES python)
  find_program(SBLIMP_CF_PATCH_PROGRAM NAMES patch)
  if(NOT SBLIMP_CF_PYTHON)
    set(SBLIMP_CF_SITL_MISSING "the firmware build runs `python`, which is not installed (Debian: python-is-python3)")
  elseif(NOT SBLIMP_CF_PATCH_PROGRAM)
    set(SBLIMP_CF_SITL_MISSING "`patch` is not installed")
  endif()
endif()

if(SBLIMP_CF_SITL_MISSING)
  message(STATUS "Crazyflie SITL firmware: not built, its tests will skip: ${SBLIMP_CF_SITL_MISSING}")
  return()
endif()

include(ExternalProject)
set(_cf_root "${CMAKE_BINARY_DIR}/_deps/crazyflie-sitl")
set(_cf_src "${_cf_root}/firmware")
set(_cf_bin "${_cf_root}/build")
ExternalProject_Add(crazyflie_sitl
  PREFIX "${_cf_root}"
  URL "${_cf_archive}"
  DOWNLOAD_EXTRACT_TIMESTAMP ON
  SOURCE_DIR "${_cf_src}"
  BINARY_DIR "${_cf_bin}"
  SOURCE_SUBDIR sitl_make
  PATCH_COMMAND ${CMAKE_COMMAND}
    "-DSRC=${_cf_src}"
    "-DFREERTOS_ARCHIVE=${_cf_freertos}"
    "-DPATCH_FILE=${_cf_patch}"
    "-DPATCH_PROGRAM=${SBLIMP_CF_PATCH_PROGRAM}"
    -P "${CMAKE_CURRENT_LIST_DIR}/SblimpCrazyflieSitlPrepare.cmake"
  CMAKE_ARGS -DCMAKE_BUILD_TYPE=Release -DCMAKE_C_COMPILER_LAUNCHER=${CMAKE_C_COMPILER_LAUNCHER}
  INSTALL_COMMAND ""
  BUILD_BYPRODUCTS "${_cf_bin}/cf2"
  LOG_CONFIGURE ON
  LOG_BUILD ON
  LOG_OUTPUT_ON_FAILURE ON)
set(SBLIMP_CF_SITL_BINARY "${_cf_bin}/cf2")
message(STATUS "Crazyflie SITL firmware: built from ${_cf_archive} into ${_cf_bin}")
