# numpy-compatible random generator (envs/numpy_rng/numpy_rng.h), shared by highway and lunar_lander.
target_sources(mdqn_envs PRIVATE ${CMAKE_CURRENT_LIST_DIR}/numpy_rng.cpp)
# Bit parity with numpy needs IEEE arithmetic exactly as written: no FMA contraction.
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/numpy_rng.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-fast-math")
