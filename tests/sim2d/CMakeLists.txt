add_executable(test_sim2d
  test_config.cpp
  test_physics.cpp
  test_render.cpp
)
target_link_libraries(test_sim2d PRIVATE foos_sim2d GTest::gtest_main)
gtest_discover_tests(test_sim2d DISCOVERY_TIMEOUT 30)
