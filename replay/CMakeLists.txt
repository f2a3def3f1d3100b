# mdqn_replay: observation storage, sum tree, samplers, buffer. Index logic is plain C++; LibTorch
# only for the batches handed to the learner.
add_library(mdqn_replay
  batch_blocks.cpp
  binary_io.cpp
  device_observations.cpp
  population_batch.cpp
  replay_buffer.cpp
  replay_config.cpp
  sampler.cpp
  sequence_store.cpp
  sum_tree.cpp
)
add_library(mdqn::replay ALIAS mdqn_replay)
target_include_directories(mdqn_replay PUBLIC ${PROJECT_SOURCE_DIR})
# torch is PUBLIC: replay_buffer.h hands out torch::Tensor batches.
target_link_libraries(mdqn_replay PUBLIC mdqn::fields ${TORCH_LIBRARIES})
mdqn_set_warnings(mdqn_replay)
