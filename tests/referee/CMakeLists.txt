# foos-referee's rules as a plain class: no process, no DDS.
add_executable(test_referee test_referee.cpp)
target_link_libraries(test_referee PRIVATE foos_referee GTest::gtest_main)
gtest_discover_tests(test_referee)
