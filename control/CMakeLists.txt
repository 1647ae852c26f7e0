# Rod controller: turns agents' rod commands (hold, power, discrete, target, primitives) into
# motor commands at the control rate. Plain library, no DDS; services/ wires it to topics.
add_library(foos_control STATIC
  src/controller_config.cpp
  src/pid.cpp
  src/rod_command.cpp
  src/rod_controller.cpp
)
target_include_directories(foos_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(foos_control PUBLIC cxx_std_20)
target_link_libraries(foos_control PUBLIC foos_config)
