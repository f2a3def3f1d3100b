mdqn_add_test_binary(mdqn_models_tests mdqn::models SOURCES
  selective_scan_test.cpp
  selective_scan_last_test.cpp
  selective_scan_autograd_test.cpp
  selective_scan_population_test.cpp
  selective_scan_ex2_poly_test.cpp
  q_network_test.cpp
  mamba_block_test.cpp
  causal_conv1d_test.cpp
  selective_scan_timing_test.cpp
  export_test.cpp
  gru_test.cpp
)
# [cuda] cases: the CUDA kernels against the CPU op; they WARN and return on a machine without a GPU.
# [emulated] cases: the CUDA forwards' source run on host threads (cuda_host_emulation.h), for CI
# without a GPU. Not in a CUDA build: its kernel templates would share symbols with the real ones,
# and there the [cuda] cases run the real kernels.
if(MDQN_HAS_CUDA_OPS)
  target_sources(mdqn_models_tests PRIVATE selective_scan_cuda_test.cpp selective_scan_cuda_long_test.cpp mamba_block_cuda_test.cpp)
else()
  target_sources(mdqn_models_tests PRIVATE selective_scan_cuda_emulation_test.cpp)
  # The kernels' `#pragma unroll` means nothing to the host compiler.
  set_source_files_properties(selective_scan_cuda_emulation_test.cpp PROPERTIES COMPILE_OPTIONS "-Wno-unknown-pragmas")
endif()
# Racecheck on the CPU: the [emulated] cases again under ThreadSanitizer, so that a missing
# __syncthreads around a shared-memory tile shows as a data race. Not part of `all` (it compiles the
# test once more, with -fsanitize=thread): scripts/reliability/scan_racecheck.sh builds and runs it.
if(NOT MDQN_HAS_CUDA_OPS AND NOT MDQN_SANITIZE AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_executable(mdqn_scan_racecheck EXCLUDE_FROM_ALL selective_scan_cuda_emulation_test.cpp)
  target_link_libraries(mdqn_scan_racecheck PRIVATE mdqn_test_main mdqn::models)
  target_compile_options(mdqn_scan_racecheck PRIVATE -fsanitize=thread -O1 -g)
  target_link_options(mdqn_scan_racecheck PRIVATE -fsanitize=thread)
endif()
