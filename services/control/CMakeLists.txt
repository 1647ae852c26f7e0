add_executable(foos-control main.cpp)
target_link_libraries(foos-control PRIVATE foos_service)
set_target_properties(foos-control PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
