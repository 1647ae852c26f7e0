# The processes (DDS services) and the foos command line tool.
add_subdirectory(foos_cli)
