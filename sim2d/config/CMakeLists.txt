# Strict YAML config reading (every key checked, errors naming file and key path) and atomic
# file writes, shared by every library that reads a config file or keeps a state file: sim2d, control, vision, learning and the services. It
# is the bottom layer, below the simulator, so it lives in the simulator's folder and depends on
# nothing of ours.
add_library(foos_config STATIC src/yaml_config.cpp src/files.cpp)
target_include_directories(foos_config PUBLIC include)
target_link_libraries(foos_config PUBLIC yaml-cpp)
