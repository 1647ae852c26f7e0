# foos-sim's table logic as a plain class: no process, no DDS.
add_executable(test_sim_table test_sim_table.cpp)
target_link_libraries(test_sim_table PRIVATE foos_sim_table GTest::gtest_main)
target_compile_definitions(test_sim_table PRIVATE FOOS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_sim_table)

add_executable(test_sim_loop test_sim_loop.cpp)
target_link_libraries(test_sim_loop PRIVATE foos_sim_table GTest::gtest_main)
gtest_discover_tests(test_sim_loop)

add_executable(test_sim_resume test_sim_resume.cpp)
target_link_libraries(test_sim_resume PRIVATE foos_sim_table GTest::gtest_main)
gtest_discover_tests(test_sim_resume)
