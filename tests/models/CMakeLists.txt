mdqn_add_test_binary(mdqn_models_tests mdqn::models SOURCES
  selective_scan_test.cpp
  selective_scan_last_test.cpp
  selective_scan_ex2_poly_test.cpp
  q_network_test.cpp
  mamba_block_test.cpp
  causal_conv1d_test.cpp
  export_test.cpp
)
# [cuda] cases: the CUDA kernels against the CPU op; they WARN and return on a machine without a GPU.
# [emulated] cases: the CUDA forwards' source run on host threads (cuda_host_emulation.h), for CI
# without a GPU. Not in a CUDA build: its kernel templates would share symbols with the real ones,
# and there the [cuda] cases run the real kernels.
if(MDQN_HAS_CUDA_OPS)
  target_sources(mdqn_models_tests PRIVATE selective_scan_cuda_test.cpp mamba_block_cuda_test.cpp)
else()
  target_sources(mdqn_models_tests PRIVATE selective_scan_cuda_emulation_test.cpp)
  # The kernels' `#pragma unroll` means nothing to the host compiler.
  set_source_files_properties(selective_scan_cuda_emulation_test.cpp PROPERTIES COMPILE_OPTIONS "-Wno-unknown-pragmas")
endif()
