# Rod control: turns agents' rod commands (hold, power, discrete, target, primitives) into
# motor commands at the control rate, a side at a time (SideController), and the in-process
# table loop (TableLoop: controllers -> motors -> physics step). Plain library, no DDS;
# services/ binds it to topics.
add_library(foos_control STATIC
  src/controller_config.cpp
  src/pid.cpp
  src/rod_command.cpp
  src/rod_controller.cpp
  src/side_controller.cpp
  src/table_loop.cpp
)
target_include_directories(foos_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(foos_control PUBLIC cxx_std_20)
target_link_libraries(foos_control PUBLIC foos_config foos_sim2d)

# Scenario files: a table, a ball, rods and timed commands (through the table loop), run for a
# duration. Used by `foos scenario` and by the tests.
add_library(foos_scenario STATIC src/scenario.cpp)
target_include_directories(foos_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(foos_scenario PUBLIC foos_control)

# Rule-based players (paper 001's opponents, a KiRo-style full-table player) and in-process
# matches on a simulated table. Side frame throughout; no DDS.
add_library(foos_players STATIC
  src/players.cpp
  src/players_paper.cpp
  src/players_classic.cpp
  src/players_match.cpp
  src/player_registry.cpp
)
target_include_directories(foos_players PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(foos_players PUBLIC foos_control foos_sim2d)

# Prints the classic presets' match results (PLAYERS.md).
add_executable(players_eval src/players_eval.cpp)
target_link_libraries(players_eval PRIVATE foos_players Threads::Threads)
set_target_properties(players_eval PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
