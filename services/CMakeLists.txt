# The processes (DDS services) and the foos command line tool.
