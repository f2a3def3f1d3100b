# mdqn_models: selective-scan op, Mamba block, encoders, embeddings, Q-network, export.
add_library(mdqn_models
  build_info.cpp
  ops/selective_scan/selective_scan.cpp
  ops/selective_scan/selective_scan_cpu.cpp
  ops/selective_scan/selective_scan_ref.cpp
)
add_library(mdqn::models ALIAS mdqn_models)
target_include_directories(mdqn_models PUBLIC ${PROJECT_SOURCE_DIR})
# torch is PUBLIC: model headers expose torch::nn modules and tensors.
target_link_libraries(mdqn_models PUBLIC ${TORCH_LIBRARIES})
if(MDQN_HAS_CUDA_OPS)
  target_compile_definitions(mdqn_models PRIVATE MDQN_HAS_CUDA_OPS)
endif()
mdqn_set_warnings(mdqn_models)
