# The bus: DDS participant, typed writers/readers with per-topic QoS, shutdown on signals, and
# the gettid cache (foos/bus/gettid_cache.h): --undefined makes every executable that links the
# bus take our `syscall` from the archive, so that libfastrtps.so's calls bind to it.
add_library(foos_bus STATIC src/bus.cpp src/qos.cpp src/gettid_cache.cpp src/guard.cpp)
target_include_directories(foos_bus PUBLIC include)
target_link_libraries(foos_bus PUBLIC foos_msgs fastrtps Threads::Threads ${CMAKE_DL_LIBS})
target_link_options(foos_bus INTERFACE "LINKER:--undefined=syscall")
