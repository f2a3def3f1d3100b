mdqn_add_test_binary(mdqn_envs_tests mdqn::envs SOURCES
  numpy_rng_test.cpp
  highway_trace.cpp
  highway_parity_test.cpp
  lunar_exact_test.cpp
  lunar_engine_test.cpp
  lunar_parity_test.cpp
)
