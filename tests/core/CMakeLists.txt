mdqn_add_test_binary(mdqn_core_tests mdqn::core SOURCES
  episode_loop_test.cpp
  experiment_config_test.cpp
  file_tree_test.cpp
  flat_optimizer_test.cpp
  progress_test.cpp
  run_files_test.cpp
  run_labels_test.cpp
  run_restart_test.cpp
  score_metrics_test.cpp
  sequence_window_test.cpp
  tensorboard_test.cpp
  tensorboard_trainer_test.cpp
  trainer_test.cpp
  learner_cuda_graph_test.cpp
  learner_summary_test.cpp
  population_learner_test.cpp
  population_trainer_test.cpp
  worker_pool_test.cpp
)
# The event-file tests read the files back with the tb library's reader (core/tensorboard).
target_link_libraries(mdqn_core_tests PRIVATE mdqn::tb)
