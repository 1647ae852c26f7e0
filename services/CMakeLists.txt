# The processes (DDS services) and the foos command line tool.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/foos_cli/CMakeLists.txt) # TEMP
  add_subdirectory(foos_cli)
endif()
