# `foos`, the command line tool: one subcommand per file (scenario_command.cpp, ...), wired
# together in main.cpp.
find_package(CLI11 CONFIG REQUIRED)

add_executable(foos
  main.cpp
  scenario_command.cpp
  up_command.cpp
  replay_command.cpp
  render_command.cpp
  recording_command.cpp
  vision_calibrate_command.cpp
  vision_track_command.cpp
  train_command.cpp
  eval_command.cpp
  plot.cpp
  plot_command.cpp
  task_command.cpp
)
target_link_libraries(foos PRIVATE foos_scenario foos_launcher CLI11::CLI11)
target_compile_definitions(foos PRIVATE FOOS_VERSION="${PROJECT_VERSION}")
target_link_libraries(foos PRIVATE foos_recording foos_recording_legacy foos_service foos_vision foos_learning)
set_target_properties(foos PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_sources(foos PRIVATE starkick_command.cpp)
target_link_libraries(foos PRIVATE foos_starkick)
# foos demo record and foos teleop (Star-Kick demonstrations), a library so tests reach them.
find_package(OpenCV REQUIRED COMPONENTS highgui)
add_library(foos_demo STATIC demo_command.cpp teleop_command.cpp)
target_include_directories(foos_demo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(foos_demo PUBLIC foos_service foos_starkick CLI11::CLI11 opencv_highgui)
target_link_libraries(foos PRIVATE foos_demo)
