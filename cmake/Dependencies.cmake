# Every find_package call of the project, made once. Required: LibTorch, yaml-cpp, spdlog, Box2D,
# Boost.Math, CLI11. Optional: OpenCV (rendering, videos, Atari preprocessing), CUDA (CudaOps.cmake).
find_package(Threads REQUIRED)

# LibTorch: Debian's libtorch-dev (1.13, CPU) by default, or a LibTorch 2.x via CMAKE_PREFIX_PATH.
find_package(Torch REQUIRED)
message(STATUS "mdqn: LibTorch ${Torch_VERSION} from ${Torch_DIR}")

find_package(yaml-cpp REQUIRED)
if(NOT TARGET yaml-cpp::yaml-cpp)
  # yaml-cpp 0.7 (Debian 12) exports a plain `yaml-cpp` target.
  add_library(yaml-cpp::yaml-cpp INTERFACE IMPORTED)
  target_link_libraries(yaml-cpp::yaml-cpp INTERFACE yaml-cpp)
endif()
find_package(spdlog REQUIRED)
find_package(box2d REQUIRED)
find_package(Boost REQUIRED)   # header-only Boost.Math (Student t distribution)
find_package(CLI11 REQUIRED)

# OpenCV's package config (libopencv-dev) is the only way to find it on Debian; keep it optional.
set(MDQN_HAVE_OPENCV OFF)
if(NOT MDQN_WITH_RENDER STREQUAL "OFF")
  find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs videoio)
  if(OpenCV_FOUND)
    set(MDQN_HAVE_OPENCV ON)
  elseif(MDQN_WITH_RENDER STREQUAL "ON")
    message(FATAL_ERROR "MDQN_WITH_RENDER=ON but OpenCV (core imgproc imgcodecs videoio) was not found")
  endif()
endif()

# ALE for the Atari envs: native ale::ale-lib or ale-py through embedded CPython (cmake/Ale.cmake).
include(Ale)

# Which BLAS the process will load: Debian's libtorch links the generic libblas.so.3, which is the
# reference BLAS unless OpenBLAS is installed (about 20x slower; performance-notes.md).
set(MDQN_BLAS_LIBRARY "unknown")
execute_process(COMMAND readlink -f /usr/lib/x86_64-linux-gnu/libblas.so.3
                OUTPUT_VARIABLE MDQN_BLAS_LIBRARY OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(MDQN_BLAS_LIBRARY STREQUAL "")
  set(MDQN_BLAS_LIBRARY "not found (torch may bundle its own BLAS, e.g. MKL)")
endif()

if(MDQN_BUILD_TESTS)
  find_package(Catch2 REQUIRED)
  include(Catch)
endif()
