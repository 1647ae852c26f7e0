# The launcher with real child processes (small shell scripts), `foos up` as a child of the
# test, and the deploy files (match cluster, docker-compose file).
add_executable(test_launcher
  test_cluster.cpp
  test_launcher.cpp
  test_up_command.cpp
  test_deploy.cpp
)
target_link_libraries(test_launcher PRIVATE foos_launcher GTest::gtest_main)
target_compile_definitions(test_launcher PRIVATE
  FOOS_CLI="$<TARGET_FILE:foos>"
  FOOS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(test_launcher foos)
gtest_discover_tests(test_launcher DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)
