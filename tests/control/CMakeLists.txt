add_executable(test_control
  test_controller_config.cpp
  test_pid.cpp
  test_rod_command.cpp
  test_rod_controller.cpp
  test_table_loop.cpp
  test_control_on_table.cpp
)
target_link_libraries(test_control PRIVATE foos_control GTest::gtest_main)
target_include_directories(test_control PRIVATE ${PROJECT_SOURCE_DIR}/tests/sim2d)
gtest_discover_tests(test_control)

add_executable(test_players test_players.cpp test_player_registry.cpp)
target_link_libraries(test_players PRIVATE foos_players GTest::gtest_main)
gtest_discover_tests(test_players DISCOVERY_TIMEOUT 30)
