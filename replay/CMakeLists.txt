# mdqn_replay: observation storage, sum tree, samplers, buffer. Index logic is plain C++; LibTorch
# only for the batches handed to the learner.
add_library(mdqn_replay INTERFACE)
add_library(mdqn::replay ALIAS mdqn_replay)
target_include_directories(mdqn_replay INTERFACE ${PROJECT_SOURCE_DIR})
