mdqn_add_test_binary(mdqn_experiments_tests mdqn::experiments SOURCES
  descriptive_test.cpp
  t_test_test.cpp
  bootstrap_test.cpp
  json_value_test.cpp
  result_table_test.cpp
  rescore_test.cpp
  eval_test.cpp
  sweep_plan_test.cpp
  sweep_only_test.cpp
  sweep_markers_test.cpp
  sweep_signal_test.cpp
  stop_with_parent_test.cpp
  sweep_completeness_test.cpp
  paper_budget_test.cpp
)
