mdqn_add_test_binary(mdqn_replay_tests mdqn::replay SOURCES
  sum_tree_test.cpp
  sampler_test.cpp
  replay_buffer_test.cpp
  sequence_equivalence_test.cpp
  checkpoint_test.cpp
  population_batch_test.cpp
  device_storage_test.cpp
  device_storage_timing_test.cpp
)
