# `foos up`'s engine: cluster files and a supervisor of child processes. No DDS: it only starts
# the services, so it builds and tests without them.
add_library(foos_launcher STATIC
  src/cluster.cpp
  src/child_process.cpp
  src/launcher.cpp
)
target_include_directories(foos_launcher PUBLIC include PRIVATE src)
target_link_libraries(foos_launcher PUBLIC foos_config)
