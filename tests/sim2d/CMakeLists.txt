add_executable(test_sim2d
  test_config.cpp
  test_physics.cpp
  test_render.cpp
  test_determinism.cpp
  test_frames.cpp
  test_match.cpp
  test_files.cpp
)
target_link_libraries(test_sim2d PRIVATE foos_sim2d GTest::gtest_main)
target_include_directories(test_sim2d PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
gtest_discover_tests(test_sim2d DISCOVERY_TIMEOUT 30)
