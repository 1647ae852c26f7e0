add_executable(test_learning
  test_mlp.cpp
  test_hyperparameters.cpp
  test_checkpoint.cpp
  test_tick_tack.cpp
  test_dribble.cpp
  test_forward_pass.cpp
  test_task_batch.cpp
  test_ppo.cpp
  test_curriculum.cpp
  test_policy_runner.cpp
)
target_link_libraries(test_learning PRIVATE foos_learning GTest::gtest_main)
gtest_discover_tests(test_learning DISCOVERY_TIMEOUT 30)

add_executable(test_shipped_policies test_shipped_policies.cpp)
target_link_libraries(test_shipped_policies PRIVATE foos_learning GTest::gtest_main)
target_compile_definitions(test_shipped_policies PRIVATE FOOS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_shipped_policies DISCOVERY_TIMEOUT 30)

add_executable(test_train_command test_train_command.cpp)
target_link_libraries(test_train_command PRIVATE foos_learning GTest::gtest_main)
target_compile_definitions(test_train_command PRIVATE FOOS_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
gtest_discover_tests(test_train_command DISCOVERY_TIMEOUT 30)

add_executable(test_pass_search test_pass_search.cpp)
target_link_libraries(test_pass_search PRIVATE GTest::gtest_main)
target_compile_definitions(test_pass_search PRIVATE FOOS_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
add_dependencies(test_pass_search pass_search)
gtest_discover_tests(test_pass_search DISCOVERY_TIMEOUT 30)

add_executable(test_policy_player test_policy_player.cpp)
target_link_libraries(test_policy_player PRIVATE foos_learning GTest::gtest_main)
target_compile_definitions(test_policy_player PRIVATE FOOS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_policy_player)

add_executable(test_policy_agent test_policy_agent.cpp)
target_link_libraries(test_policy_agent PRIVATE foos_learning GTest::gtest_main)
target_compile_definitions(test_policy_agent PRIVATE FOOS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_policy_agent)
