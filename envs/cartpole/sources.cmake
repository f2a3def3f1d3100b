# CartPole-v1 (envs/cartpole/), registered in envs/registry.cpp. Bit parity with Gymnasium needs the
# float64 physics exactly as written: no FMA contraction, no fast-math.
set(_mdqn_cartpole_sources
  ${CMAKE_CURRENT_LIST_DIR}/cartpole.cpp
  ${CMAKE_CURRENT_LIST_DIR}/cartpole_render.cpp
)
target_sources(mdqn_envs PRIVATE ${_mdqn_cartpole_sources})
set_source_files_properties(${_mdqn_cartpole_sources} PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-fast-math")
