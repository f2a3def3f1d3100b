mdqn_add_test_binary(mdqn_util_tests mdqn::util SOURCES
  json_text_test.cpp
)
