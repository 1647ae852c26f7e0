# `foos`, the command line tool: one subcommand per file (scenario_command.cpp, ...), wired
# together in main.cpp.
find_package(CLI11 CONFIG REQUIRED)

add_executable(foos
  main.cpp
  scenario_command.cpp
  up_command.cpp
  replay_command.cpp
  render_command.cpp
  vision_calibrate_command.cpp
  vision_track_command.cpp
  train_command.cpp
  eval_command.cpp
  plot.cpp
  plot_command.cpp
)
target_link_libraries(foos PRIVATE foos_scenario foos_launcher CLI11::CLI11)
target_compile_definitions(foos PRIVATE FOOS_VERSION="${PROJECT_VERSION}")
target_link_libraries(foos PRIVATE foos_recording foos_service foos_vision foos_learning)
set_target_properties(foos PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_sources(foos PRIVATE starkick_command.cpp)
target_link_libraries(foos PRIVATE foos_starkick)
