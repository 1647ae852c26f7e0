add_subdirectory(sim2d)
add_subdirectory(control)
add_subdirectory(bench)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/scenario/CMakeLists.txt) # TEMP
  add_subdirectory(scenario)
endif()
