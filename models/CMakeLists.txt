# mdqn_models: selective-scan op, Mamba block, encoders, embeddings, Q-network, export.
add_library(mdqn_models
  build_info.cpp
  embedding.cpp
  encoder.cpp
  model_config.cpp
  export/policy_export.cpp
  export/torchscript_source.cpp
  lstm.cpp
  mamba_block.cpp
  q_head.cpp
  population_layers.cpp
  q_network.cpp
  ops/causal_conv1d/causal_conv1d.cpp
  ops/selective_scan/selective_scan.cpp
  ops/selective_scan/selective_scan_cpu.cpp
  ops/selective_scan/selective_scan_cpu_default.cpp
  ops/selective_scan/selective_scan_ref.cpp
)
# Each encoder kind is one file in encoders/ (registered in encoders/kinds.def): adding one edits no list here.
file(GLOB mdqn_encoder_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/encoders/*.cpp)
target_sources(mdqn_models PRIVATE ${mdqn_encoder_sources})
add_library(mdqn::models ALIAS mdqn_models)
target_include_directories(mdqn_models PUBLIC ${PROJECT_SOURCE_DIR})
# torch is PUBLIC: model headers expose torch::nn modules and tensors.
target_link_libraries(mdqn_models PUBLIC mdqn::fields ${TORCH_LIBRARIES} PRIVATE mdqn::util)
if(MDQN_HAS_CUDA_OPS)
  target_compile_definitions(mdqn_models PRIVATE MDQN_HAS_CUDA_OPS)
  target_sources(mdqn_models PRIVATE
    ops/selective_scan/selective_scan_cuda.cpp
    ops/selective_scan/selective_scan_fwd_f32.cu
    ops/selective_scan/selective_scan_bwd_f32.cu
  )
  # Set after find_package(Torch), which resets CUDA_ARCHITECTURES (pytorch#115937).
  set_target_properties(mdqn_models PROPERTIES CUDA_ARCHITECTURES "${MDQN_CUDA_ARCHITECTURES}"
                                               CUDA_STANDARD 17 CUDA_STANDARD_REQUIRED ON)
endif()
mdqn_set_warnings(mdqn_models)
# The fused scan's N-lane loops only vectorise when GCC may if-convert float compares and
# float->int conversions; this changes no result (no reassociation, unlike -ffast-math).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  # -Wno-psabi: GCC notes that the baseline copy passes 32-byte vectors differently from an AVX build
  # (a #pragma does not silence it, only the flag); they cross internal functions only.
  set_source_files_properties(ops/selective_scan/selective_scan_cpu_default.cpp
                              PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;$<$<CXX_COMPILER_ID:GNU>:-Wno-psabi>")
  # A second copy of the kernel for AVX2 + FMA, picked at run time (selective_scan_cpu.cpp).
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
    target_sources(mdqn_models PRIVATE ops/selective_scan/selective_scan_cpu_avx2.cpp)
    set_source_files_properties(ops/selective_scan/selective_scan_cpu_avx2.cpp
                                PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-mavx2;-mfma")
    set_source_files_properties(ops/selective_scan/selective_scan_cpu.cpp PROPERTIES COMPILE_DEFINITIONS MDQN_SCAN_HAVE_AVX2)
  endif()
endif()
