add_executable(foos-starkick main.cpp)
target_link_libraries(foos-starkick PRIVATE foos_service foos_starkick)
target_compile_definitions(foos-starkick PRIVATE
  FOOS_DEFAULT_DEMO="${PROJECT_SOURCE_DIR}/learning/demos/slide_kick_synth.pb")
set_target_properties(foos-starkick PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
