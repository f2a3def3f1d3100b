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

# Each env family lists its own sources in <family>/sources.cmake (target_sources on mdqn_envs),
# so adding an env touches only its folder and one line of registry.cpp.
foreach(family numpy_rng highway lunar_lander atari)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${family}/sources.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${family}/sources.cmake)
  endif()
endforeach()
