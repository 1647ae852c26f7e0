add_executable(foos-sim main.cpp)
target_link_libraries(foos-sim PRIVATE foos_service foos_vision)
set_target_properties(foos-sim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
