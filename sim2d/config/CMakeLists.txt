# Strict YAML config reading (every key checked, errors naming file and key path), shared by
# every library that reads a config file: sim2d, control, vision, learning and the services. It
# is the bottom layer, below the simulator, so it lives in the simulator's folder and depends on
# nothing of ours.
add_library(foos_config STATIC src/yaml_config.cpp)
target_include_directories(foos_config PUBLIC include)
target_link_libraries(foos_config PUBLIC yaml-cpp)
