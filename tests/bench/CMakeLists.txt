# Benchmarks print tables; they are not timed tests. The smoke test only checks they still run.
add_executable(bench_sim2d bench_sim2d.cpp)
target_link_libraries(bench_sim2d PRIVATE foos_sim2d)
set_target_properties(bench_sim2d PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
add_test(NAME bench_sim2d_runs COMMAND bench_sim2d 0.05)

add_executable(bench_bus bench_bus.cpp)
target_link_libraries(bench_bus PRIVATE foos_service)
target_compile_definitions(bench_bus PRIVATE FOOS_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
                                             FOOS_DDS_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/localhost.xml"
                                             FOOS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(bench_bus PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
add_test(NAME bench_bus_runs COMMAND bench_bus 0.5)
set_tests_properties(bench_bus_runs PROPERTIES TIMEOUT 120 LABELS services)

add_executable(bench_vision bench_vision.cpp)
target_link_libraries(bench_vision PRIVATE foos_service foos_vision)
target_compile_definitions(bench_vision PRIVATE FOOS_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
                                                FOOS_DDS_PROFILE="${PROJECT_SOURCE_DIR}/deploy/dds/localhost.xml"
                                                FOOS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(bench_vision PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
add_test(NAME bench_vision_runs COMMAND bench_vision 0.1)
set_tests_properties(bench_vision_runs PROPERTIES TIMEOUT 120 LABELS services)

add_executable(bench_learning bench_learning.cpp)
target_link_libraries(bench_learning PRIVATE foos_learning)
set_target_properties(bench_learning PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
add_test(NAME bench_learning_runs COMMAND bench_learning 0.02)

add_executable(bench_ppo bench_ppo.cpp)
target_link_libraries(bench_ppo PRIVATE foos_learning)
set_target_properties(bench_ppo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
add_test(NAME bench_ppo_runs COMMAND bench_ppo 0.05 4 16 2)
