find_package(benchmark REQUIRED)
add_executable(solver_bench solver_bench.cc)
target_link_libraries(solver_bench PRIVATE gaitlift::reconstruct gaitlift::synth gaitlift_test_support benchmark::benchmark)
gaitlift_target_defaults(solver_bench)
