add_executable(test_scenario test_scenario.cpp)
target_link_libraries(test_scenario PRIVATE foos_scenario GTest::gtest_main)
target_include_directories(test_scenario PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_scenario PRIVATE
  FOOS_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim2d/scenarios")
gtest_discover_tests(test_scenario DISCOVERY_TIMEOUT 30)
