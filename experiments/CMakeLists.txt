# mdqn_experiments: the CLI, sweep runner, statistics, tables; mdqn_bench (bench/): the benchmarks;
# and the `mdqn` binary.
add_library(mdqn_experiments
  cli/run_cli.cpp
  cli/cmd_rollout.cpp
  cli/cmd_export.cpp
  cli/cmd_eval.cpp
  eval/export_run.cpp
  eval/policy_eval.cpp
  eval/video_writer.cpp
  rollout/policies.cpp
  rollout/rollout.cpp
  cli/cmd_version.cpp
  cli/cmd_config.cpp
  cli/cmd_config_lists.cpp
  cli/cmd_train.cpp
  cli/cmd_sweep.cpp
  sweep/sweep_spec.cpp
  sweep/populations.cpp
  sweep/sweep_plan.cpp
  sweep/sweep_runner.cpp
  sweep/stop_with_parent.cpp
  sweep/run_markers.cpp
  sweep/run_filter.cpp
  cli/cmd_table.cpp
  cli/cmd_rescore.cpp
  rescore/rescore.cpp
  stats/descriptive.cpp
  stats/t_test.cpp
  stats/bootstrap.cpp
  tables/json_value.cpp
  tables/run_record.cpp
  tables/reference.cpp
  tables/result_table.cpp
  tables/table_writers.cpp
  tables/paper_budget.cpp
  tables/sweep_completeness.cpp
)
add_library(mdqn::experiments ALIAS mdqn_experiments)
target_include_directories(mdqn_experiments PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(mdqn_experiments PRIVATE MDQN_VERSION="${PROJECT_VERSION}")
target_link_libraries(mdqn_experiments PUBLIC mdqn::core CLI11::CLI11 box2d::box2d PRIVATE mdqn::util)
if(MDQN_HAVE_OPENCV)
  target_link_libraries(mdqn_experiments PRIVATE ${OpenCV_LIBS})
  set_property(SOURCE eval/video_writer.cpp APPEND PROPERTY COMPILE_DEFINITIONS MDQN_HAVE_OPENCV=1)
endif()
mdqn_set_warnings(mdqn_experiments)

add_subdirectory(bench)

add_executable(mdqn apps/mdqn_main.cpp)
target_link_libraries(mdqn PRIVATE mdqn::experiments mdqn::bench)
mdqn_set_warnings(mdqn)
# The binary sits at the top of the build tree: build/mdqn.
set_target_properties(mdqn PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
