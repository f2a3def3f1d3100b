# mamba-dqn: a C++17 LibTorch framework for deep Q-learning with sequence encoders.
cmake_minimum_required(VERSION 3.18)
project(mamba_dqn VERSION 0.1.0 LANGUAGES C CXX)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
  message(FATAL_ERROR "In-source builds are refused: use `cmake -S . -B build` "
                      "(and remove CMakeCache.txt and CMakeFiles/ created here).")
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MDQN_BUILD_TESTS "Build the Catch2 test binaries" ${PROJECT_IS_TOP_LEVEL})
option(MDQN_BUILD_FUZZERS "Build the libFuzzer harnesses of tests/fuzz (clang only)" OFF)
set(MDQN_WITH_CUDA_OPS AUTO CACHE STRING "Build the CUDA selective-scan kernels (AUTO, ON, OFF)")
set(MDQN_WITH_RENDER AUTO CACHE STRING "Build OpenCV rendering, videos and Atari preprocessing (AUTO, ON, OFF)")
set(MDQN_SANITIZE "" CACHE STRING "Sanitizers for our targets: empty, or address,undefined")
foreach(opt MDQN_WITH_CUDA_OPS MDQN_WITH_RENDER)
  if(NOT ${opt} MATCHES "^(AUTO|ON|OFF)$")
    message(FATAL_ERROR "${opt} must be AUTO, ON or OFF, got '${${opt}}'")
  endif()
endforeach()
if(NOT MDQN_SANITIZE MATCHES "^(|address|undefined|address,undefined|thread)$")
  message(FATAL_ERROR "MDQN_SANITIZE must be empty, address, undefined, address,undefined or thread; got '${MDQN_SANITIZE}'")
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(Dependencies)
include(Warnings)
include(CudaOps)

# Dependencies point down only: fields <- config <- envs, replay, models <- core <- experiments (and
# its bench/).
add_subdirectory(util)
add_subdirectory(fields)
add_subdirectory(config)
add_subdirectory(envs)
add_subdirectory(replay)
add_subdirectory(models)
add_subdirectory(core)
add_subdirectory(experiments)

if(MDQN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MDQN_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()

include(Summary)
