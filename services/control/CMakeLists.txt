add_executable(foos-control main.cpp)
target_link_libraries(foos-control PRIVATE foos_service foos_players)
set_target_properties(foos-control PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
