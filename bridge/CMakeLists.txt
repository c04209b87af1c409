# bridge/: what it takes to fly real Crazyflies. Libraries with no DDS in
# them (the CRTP codec, the NatNet decoder) and the tools around them.
foreach(part crtp natnet link connection virtual node)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
