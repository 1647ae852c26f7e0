add_executable(foos-agent main.cpp)
target_link_libraries(foos-agent PRIVATE foos_service foos_players foos_learning)
set_target_properties(foos-agent PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
