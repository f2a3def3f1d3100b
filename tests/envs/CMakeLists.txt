mdqn_add_test_binary(mdqn_envs_tests mdqn::envs SOURCES
  numpy_rng_test.cpp
  highway_test.cpp
  highway_trace.cpp
  highway_parity_test.cpp
  lunar_exact_test.cpp
  lunar_engine_test.cpp
  lunar_parity_test.cpp
  cartpole_test.cpp
  env_hooks_test.cpp
  env_option_lists_test.cpp
)
# Atari tests only where an ALE backend was configured (cmake/Ale.cmake).
if(MDQN_HAVE_ALE)
  target_sources(mdqn_envs_tests PRIVATE atari_md5_test.cpp atari_preprocessing_test.cpp atari_env_test.cpp
                                         atari_bench_test.cpp)
endif()
