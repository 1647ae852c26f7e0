add_executable(test_learning
  test_mlp.cpp
  test_hyperparameters.cpp
  test_checkpoint.cpp
  test_tick_tack.cpp
  test_task_batch.cpp
  test_ppo.cpp
)
target_link_libraries(test_learning PRIVATE foos_learning GTest::gtest_main)
gtest_discover_tests(test_learning DISCOVERY_TIMEOUT 30)
