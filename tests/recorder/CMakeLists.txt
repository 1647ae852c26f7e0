# Recordings: the FOOSREC2 file format on its own, and foos-recorder / foos render / foos replay against
# real processes (which need the binaries built first).
add_executable(test_recording test_recording.cpp)
target_link_libraries(test_recording PRIVATE foos_recording GTest::gtest_main)
gtest_discover_tests(test_recording DISCOVERY_TIMEOUT 30)

add_executable(test_recorder_processes test_recorder_processes.cpp)
target_link_libraries(test_recorder_processes PRIVATE foos_recording_legacy foos_sim2d GTest::gtest_main)
target_compile_definitions(test_recorder_processes PRIVATE
  FOOS_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  FOOS_DDS_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/localhost.xml")
add_dependencies(test_recorder_processes foos-sim foos-control foos-recorder foos)
gtest_discover_tests(test_recorder_processes DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60)

# FOOSREC1 (protobuf) recordings: their conversion to FOOSREC2.
add_executable(test_recording_legacy test_recording_legacy.cpp)
target_link_libraries(test_recording_legacy PRIVATE foos_recording_legacy GTest::gtest_main)
gtest_discover_tests(test_recording_legacy DISCOVERY_TIMEOUT 30)
