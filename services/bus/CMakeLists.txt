# The bus: DDS participant, typed writers/readers with per-topic QoS, shutdown on signals.
add_library(foos_bus STATIC src/bus.cpp src/qos.cpp)
target_include_directories(foos_bus PUBLIC include)
target_link_libraries(foos_bus PUBLIC foos_msgs fastrtps Threads::Threads)
