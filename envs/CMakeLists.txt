# mdqn_envs: environments and their registry. Plain C++ (no LibTorch): envs write float buffers.
add_library(mdqn_envs
  env.cpp
  option_layer.cpp
  registry.cpp
)
add_library(mdqn::envs ALIAS mdqn_envs)
# Includes are rooted at the repository root ("envs/env.h"), for us and for consumers.
target_include_directories(mdqn_envs PUBLIC ${PROJECT_SOURCE_DIR})
# Options are decoded by the config reader (envs/option_layer.h), the one strict reader.
target_link_libraries(mdqn_envs PUBLIC mdqn::fields PRIVATE mdqn::config)
mdqn_set_warnings(mdqn_envs)

# Each env family lists its own sources in <family>/sources.cmake (target_sources on mdqn_envs),
# so adding an env touches only its folder and one line of registry.cpp. The glob re-runs at build
# time (CONFIGURE_DEPENDS), so a new folder is picked up without a manual reconfigure. numpy_rng,
# which the envs share, comes first; the rest in sorted order.
file(GLOB _mdqn_env_families CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/sources.cmake)
list(SORT _mdqn_env_families)
set(_mdqn_rng_family ${CMAKE_CURRENT_SOURCE_DIR}/numpy_rng/sources.cmake)
if(_mdqn_rng_family IN_LIST _mdqn_env_families)
  list(REMOVE_ITEM _mdqn_env_families ${_mdqn_rng_family})
  list(PREPEND _mdqn_env_families ${_mdqn_rng_family})
endif()
foreach(_family_sources IN LISTS _mdqn_env_families)
  include(${_family_sources})
endforeach()
