# The processes (DDS services) and the foos command line tool.
add_subdirectory(bus)
add_subdirectory(common)
add_subdirectory(sim)
add_subdirectory(control)
add_subdirectory(foos_cli)
