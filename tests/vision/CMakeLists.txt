add_executable(test_vision
  test_camera.cpp
  test_calibration.cpp
  test_detector.cpp
  test_tracker.cpp
  test_sim_camera.cpp
  test_frame_source.cpp
)
target_link_libraries(test_vision PRIVATE foos_vision GTest::gtest_main)
target_compile_definitions(test_vision PRIVATE FOOS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_vision DISCOVERY_TIMEOUT 30)

# The whole chain on rendered frames (simulated camera -> pipeline).
add_executable(test_vision_accuracy test_vision_accuracy.cpp)
target_link_libraries(test_vision_accuracy PRIVATE foos_vision GTest::gtest_main)
gtest_discover_tests(test_vision_accuracy DISCOVERY_TIMEOUT 30)

# The command line tools on the shipped examples and on rendered frames.
add_executable(test_vision_cli test_vision_cli.cpp)
target_link_libraries(test_vision_cli PRIVATE foos_vision GTest::gtest_main)
target_compile_definitions(test_vision_cli PRIVATE FOOS_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
                                                   FOOS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_vision_cli DISCOVERY_TIMEOUT 30)
