# mdqn_fields: the field-list interface that every config struct implements (header-only, no
# dependencies), below models, replay and envs.
add_library(mdqn_fields INTERFACE)
add_library(mdqn::fields ALIAS mdqn_fields)
target_include_directories(mdqn_fields INTERFACE ${PROJECT_SOURCE_DIR})
