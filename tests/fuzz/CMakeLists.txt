# libFuzzer harnesses (clang only; MDQN_BUILD_FUZZERS=ON). They compile the torch-free input
# parsers directly, with coverage instrumentation, so a fuzz build needs no instrumented LibTorch:
#   config_fuzz   YAML text -> load_experiment (reader, includes, every section decoder, env checks)
#   summary_fuzz  JSON text -> parse_json / read_run_record (what `mdqn table` reads from summary.json)
# scripts/reliability/fuzz.sh builds and runs them with a time box, seeded from experiments/configs.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "MDQN_BUILD_FUZZERS needs clang (libFuzzer); configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
set(fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

add_executable(mdqn_config_fuzz config_fuzz.cpp
  ${PROJECT_SOURCE_DIR}/config/config_error.cpp
  ${PROJECT_SOURCE_DIR}/config/config_layers.cpp
  ${PROJECT_SOURCE_DIR}/config/config_reader.cpp
  ${PROJECT_SOURCE_DIR}/config/config_text.cpp
  ${PROJECT_SOURCE_DIR}/config/yaml_document.cpp
  ${PROJECT_SOURCE_DIR}/config/config_fields.cpp
  ${PROJECT_SOURCE_DIR}/core/config_yaml_models.cpp
  ${PROJECT_SOURCE_DIR}/core/config_yaml_replay.cpp
  ${PROJECT_SOURCE_DIR}/core/experiment_config.cpp
  # the run, agent and replay sections' field lists (and the run labels the run section checks)
  ${PROJECT_SOURCE_DIR}/core/agent_config.cpp
  ${PROJECT_SOURCE_DIR}/core/run_labels.cpp
  ${PROJECT_SOURCE_DIR}/replay/replay_config.cpp)
target_include_directories(mdqn_config_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
# mdqn::models: the model section's field lists and the encoder registry (models/model_config.cpp,
# models/encoders/) decode it.
target_link_libraries(mdqn_config_fuzz PRIVATE yaml-cpp::yaml-cpp mdqn::envs mdqn::models)

add_executable(mdqn_summary_fuzz summary_fuzz.cpp
  ${PROJECT_SOURCE_DIR}/experiments/tables/json_value.cpp
  ${PROJECT_SOURCE_DIR}/experiments/tables/run_record.cpp
  # load_sweep_runs classifies the run folders (expected_runs.txt, failed.txt) and lists them
  ${PROJECT_SOURCE_DIR}/experiments/tables/sweep_completeness.cpp
  ${PROJECT_SOURCE_DIR}/experiments/sweep/run_markers.cpp
  ${PROJECT_SOURCE_DIR}/core/run_files.cpp
  ${PROJECT_SOURCE_DIR}/core/file_tree.cpp)
target_include_directories(mdqn_summary_fuzz PRIVATE ${PROJECT_SOURCE_DIR})

foreach(t mdqn_config_fuzz mdqn_summary_fuzz)
  target_compile_features(${t} PRIVATE cxx_std_17)
  target_compile_options(${t} PRIVATE ${fuzz_flags})
  target_link_options(${t} PRIVATE ${fuzz_flags})
endforeach()
