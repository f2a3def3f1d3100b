# Decides whether the CUDA selective-scan kernels are built: only when the LibTorch found has CUDA
# (TARGET torch_cuda) and a CUDA compiler exists. MDQN_WITH_CUDA_OPS=ON makes a missing part fatal.
include(CheckLanguage)
set(MDQN_HAS_CUDA_OPS OFF)
set(MDQN_CUDA_REASON "")
if(MDQN_WITH_CUDA_OPS STREQUAL "OFF")
  set(MDQN_CUDA_REASON "disabled by MDQN_WITH_CUDA_OPS=OFF")
elseif(NOT TARGET torch_cuda)
  set(MDQN_CUDA_REASON "the LibTorch found has no CUDA")
else()
  check_language(CUDA)
  if(CMAKE_CUDA_COMPILER)
    enable_language(CUDA)
    set(MDQN_HAS_CUDA_OPS ON)
  else()
    set(MDQN_CUDA_REASON "no CUDA compiler found")
  endif()
endif()
if(MDQN_WITH_CUDA_OPS STREQUAL "ON" AND NOT MDQN_HAS_CUDA_OPS)
  message(FATAL_ERROR "MDQN_WITH_CUDA_OPS=ON but the CUDA ops cannot be built: ${MDQN_CUDA_REASON}")
endif()
# Hopper (H100/H200) plus common earlier chips; find_package(Torch) resets CUDA_ARCHITECTURES, so the
# models library sets this on its target afterwards (pytorch#115937).
set(MDQN_CUDA_ARCHITECTURES "80;90" CACHE STRING "CUDA architectures for the selective-scan kernels")
