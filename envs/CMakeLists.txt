# mdqn_envs: environments and their registry. Plain C++ (no LibTorch): envs write float buffers.
add_library(mdqn_envs
  env.cpp
  env_options.cpp
  registry.cpp
)
add_library(mdqn::envs ALIAS mdqn_envs)
# Includes are rooted at the repository root ("envs/env.h"), for us and for consumers.
target_include_directories(mdqn_envs PUBLIC ${PROJECT_SOURCE_DIR})
mdqn_set_warnings(mdqn_envs)
