# highway-fast-v0 (envs/highway/). Bit parity with upstream needs IEEE arithmetic exactly as
# written: no FMA contraction, no fast-math.
set(_mdqn_highway_sources
  ${CMAKE_CURRENT_LIST_DIR}/highway_config.cpp
  ${CMAKE_CURRENT_LIST_DIR}/highway_road.cpp
  ${CMAKE_CURRENT_LIST_DIR}/highway_collision.cpp
  ${CMAKE_CURRENT_LIST_DIR}/highway_env.cpp
)
target_sources(mdqn_envs PRIVATE ${_mdqn_highway_sources})
set_source_files_properties(${_mdqn_highway_sources} PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-fast-math")
