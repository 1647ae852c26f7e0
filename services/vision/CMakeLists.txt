add_executable(foos-vision main.cpp convert.cpp)
target_link_libraries(foos-vision PRIVATE foos_service foos_vision)
set_target_properties(foos-vision PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
