add_executable(test_starkick
  test_lock.cpp
  test_slide_kick.cpp
  test_files.cpp
  test_experiment.cpp
  test_trial.cpp
  test_session.cpp
)
target_link_libraries(test_starkick PRIVATE foos_starkick GTest::gtest_main)
gtest_discover_tests(test_starkick DISCOVERY_TIMEOUT 30)
target_compile_definitions(test_starkick PRIVATE FOOS_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
