# mdqn_bench: the benchmarks behind `mdqn bench <what>` (bench_command.cpp), a library of their own
# so that mdqn_experiments carries none of them; only the mdqn binary links it.
add_library(mdqn_bench
  bench_command.cpp
  benchmarks.cpp
  bench_report.cpp
  bench_blas.cpp
  bench_env.cpp
  bench_population.cpp
  bench_replay.cpp
  bench_scan.cpp
  bench_scan_cuda.cpp
  bench_train.cpp
  bench_train_cuda.cpp
  python_reference.cpp
)
add_library(mdqn::bench ALIAS mdqn_bench)
target_include_directories(mdqn_bench PUBLIC ${PROJECT_SOURCE_DIR})
# To find scripts/bench/ (the Python reference update) next to the sources.
target_compile_definitions(mdqn_bench PRIVATE MDQN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(mdqn_bench PUBLIC mdqn::core CLI11::CLI11 PRIVATE mdqn::util)
mdqn_set_warnings(mdqn_bench)
