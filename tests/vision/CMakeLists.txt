add_executable(test_vision
  test_camera.cpp
  test_calibration.cpp
  test_detector.cpp
  test_tracker.cpp
  test_sim_camera.cpp
)
target_link_libraries(test_vision PRIVATE foos_vision GTest::gtest_main)
gtest_discover_tests(test_vision DISCOVERY_TIMEOUT 30)

# The whole chain on rendered frames (simulated camera -> pipeline).
add_executable(test_vision_accuracy test_vision_accuracy.cpp)
target_link_libraries(test_vision_accuracy PRIVATE foos_vision GTest::gtest_main)
gtest_discover_tests(test_vision_accuracy DISCOVERY_TIMEOUT 30)
