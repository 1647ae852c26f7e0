# Benchmarks print tables; they are not timed tests. The smoke test only checks they still run.
add_executable(bench_sim2d bench_sim2d.cpp)
target_link_libraries(bench_sim2d PRIVATE foos_sim2d)
set_target_properties(bench_sim2d PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
add_test(NAME bench_sim2d_runs COMMAND bench_sim2d 0.05)
