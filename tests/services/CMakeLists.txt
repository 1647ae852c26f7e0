# Real processes on real DDS, on loopback.
add_executable(test_services test_sim_control_services.cpp test_dds_profiles.cpp test_convert.cpp
                             test_table_reset.cpp test_announcer.cpp test_gettid_cache.cpp
                             test_dds_domain.cpp test_validate.cpp test_wire_fuzz.cpp
                             test_security.cpp test_deadline.cpp)
target_link_libraries(test_services PRIVATE foos_service GTest::gtest_main)
target_include_directories(test_services PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(test_services PRIVATE FOOS_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
                                                 FOOS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                 FOOS_DDS_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/localhost.xml")
gtest_discover_tests(test_services DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60 LABELS services)

add_executable(test_match test_match.cpp)
target_link_libraries(test_match PRIVATE foos_recording foos_service GTest::gtest_main)
target_compile_definitions(test_match PRIVATE FOOS_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
                                              FOOS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                              FOOS_DDS_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/localhost.xml")
gtest_discover_tests(test_match DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 600 LABELS services)

add_executable(test_vision_service test_vision_service.cpp)
target_link_libraries(test_vision_service PRIVATE foos_service foos_vision GTest::gtest_main)
target_compile_definitions(test_vision_service PRIVATE FOOS_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
                                                       FOOS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                       FOOS_DDS_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/localhost.xml")
gtest_discover_tests(test_vision_service DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 60 LABELS services)

add_executable(test_agent test_agent.cpp)
target_link_libraries(test_agent PRIVATE foos_service foos_learning foos_recording GTest::gtest_main)
target_compile_definitions(test_agent PRIVATE FOOS_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
                                              FOOS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                              FOOS_DDS_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/localhost.xml")
gtest_discover_tests(test_agent DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 180 LABELS services)

add_executable(test_starkick_service test_starkick_service.cpp)
target_link_libraries(test_starkick_service PRIVATE foos_service foos_starkick GTest::gtest_main)
target_compile_definitions(test_starkick_service PRIVATE FOOS_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
                                                         FOOS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                         FOOS_DDS_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/localhost.xml")
gtest_discover_tests(test_starkick_service DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 240 LABELS services)

add_executable(test_demo_teleop test_demo_teleop.cpp)
target_link_libraries(test_demo_teleop PRIVATE foos_demo GTest::gtest_main)
target_compile_definitions(test_demo_teleop PRIVATE FOOS_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
                                                    FOOS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                    FOOS_DDS_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/localhost.xml")
gtest_discover_tests(test_demo_teleop DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120 LABELS services)
