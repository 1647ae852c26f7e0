# The simulated table's logic without DDS (sim::SimTable), and foos-sim, which binds it to the
# topics.
add_library(foos_sim_table STATIC src/sim_table.cpp src/sim_loop.cpp src/state_file.cpp)
target_include_directories(foos_sim_table PUBLIC include)
target_link_libraries(foos_sim_table PUBLIC foos_lockstep foos_vision)

add_executable(foos-sim main.cpp)
target_link_libraries(foos-sim PRIVATE foos_service foos_sim_table)
set_target_properties(foos-sim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
