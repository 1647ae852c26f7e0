add_subdirectory(sim2d)
add_subdirectory(control)
add_subdirectory(bench)
add_subdirectory(scenario)
