add_subdirectory(sim2d)
add_subdirectory(control)
