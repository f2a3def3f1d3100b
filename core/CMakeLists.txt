# mdqn_core: experiment config decoding (mdqn::config), logging (spdlog), progress, agent, trainer.
# TensorBoard event files (protobuf) are a library of their own without LibTorch: core/tensorboard.
add_subdirectory(tensorboard)
add_library(mdqn_core
  agent_config.cpp
  allocator.cpp
  config_yaml_models.cpp
  config_yaml_replay.cpp
  experiment_config.cpp
  checkpoint.cpp
  cuda_graph.cpp
  episode_loop.cpp
  evaluation.cpp
  file_tree.cpp
  flat_optimizer.cpp
  graphed_update.cpp
  learner.cpp
  greedy_actor.cpp
  logging.cpp
  population_checkpoint.cpp
  population_config.cpp
  progress.cpp
  run_files.cpp
  run_labels.cpp
  run_lock.cpp
  score_metrics.cpp
  sequence_window.cpp
  tensorboard_log.cpp
  trainer.cpp
  worker_pool.cpp
)
add_library(mdqn::core ALIAS mdqn_core)
target_include_directories(mdqn_core PUBLIC ${PROJECT_SOURCE_DIR})
# mdqn::config (and its yaml-cpp) is PUBLIC: core/experiment_config.h declares decoders over
# config::ConfigReader. spdlog is PRIVATE and linked before torch so Debian's fmt headers win over
# the fmt bundled in PyTorch 2.x.
target_link_libraries(mdqn_core
  PRIVATE spdlog::spdlog mdqn::tb mdqn::util
  PUBLIC mdqn::config mdqn::envs mdqn::replay mdqn::models)
# CUDA graphs of the update step (run.cuda_graph) need only a LibTorch with CUDA, not nvcc.
if(TARGET torch_cuda)
  target_compile_definitions(mdqn_core PRIVATE MDQN_HAS_CUDA_GRAPHS)
endif()
mdqn_set_warnings(mdqn_core)
