# The lockstep protocol as plain classes: no process, no DDS.
add_executable(test_lockstep test_lockstep.cpp)
target_link_libraries(test_lockstep PRIVATE foos_lockstep GTest::gtest_main)
gtest_discover_tests(test_lockstep)
