# mdqn_config: the strict YAML config reader (typed reads with ranges, unknown keys rejected, every
# issue collected with file:line) and the YAML ends of the field lists (fields/). No LibTorch, so
# envs, replay and models can decode their own options with it. yaml-cpp is PUBLIC:
# config/config_reader.h exposes YAML::Node in ConfigLayer.
add_library(mdqn_config
  config_error.cpp
  config_fields.cpp
  config_layers.cpp
  config_reader.cpp
  config_text.cpp
  yaml_document.cpp
)
add_library(mdqn::config ALIAS mdqn_config)
target_include_directories(mdqn_config PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mdqn_config PUBLIC yaml-cpp::yaml-cpp mdqn::fields)
mdqn_set_warnings(mdqn_config)
