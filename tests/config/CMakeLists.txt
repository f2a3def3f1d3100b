mdqn_add_test_binary(mdqn_config_tests mdqn::config SOURCES
  config_reader_test.cpp
)
