# mdqn_util: header-only helpers with no dependencies (util/json_text.h), below every library.
add_library(mdqn_util INTERFACE)
add_library(mdqn::util ALIAS mdqn_util)
target_include_directories(mdqn_util INTERFACE ${PROJECT_SOURCE_DIR})
