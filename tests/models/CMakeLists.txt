mdqn_add_test_binary(mdqn_models_tests mdqn::models SOURCES
  selective_scan_test.cpp
)
