# Tests of bridge/: one folder per bridge part.
foreach(part crtp natnet link connection virtual node sitl)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
