mdqn_add_test_binary(mdqn_envs_tests mdqn::envs SOURCES
  numpy_rng_test.cpp
)
