add_executable(foos-opponent main.cpp)
target_link_libraries(foos-opponent PRIVATE foos_service foos_players foos_learning)
set_target_properties(foos-opponent PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
