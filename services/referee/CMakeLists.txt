add_executable(foos-referee main.cpp)
target_link_libraries(foos-referee PRIVATE foos_service)
set_target_properties(foos-referee PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
