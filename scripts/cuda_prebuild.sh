#!/usr/bin/env bash
# Builds the CUDA binaries that scripts/cuda_device_run.sh needs (mdqn, the models', core and replay tests) here, on
# a CPU machine with nvcc, against the pip torch wheel that the GPU machine has, so that a short GPU
# lease is not spent compiling. Output: .gpu-prebuilt/ (stripped; carry it and set
# MDQN_PREBUILT=.gpu-prebuilt). The binaries find that machine's torch through LD_LIBRARY_PATH, set
# by cuda_device_run.sh; if they do not load there, it builds as usual.
# Usage: bash scripts/cuda_prebuild.sh [torch version, default 2.11.0] [python tag, default 312]
# Needs: nvcc and the CUDA toolkit (CUDACXX or /usr/local/cuda), pip (~530 MB download, cached).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
version="${1:-2.11.0}"
pytag="${2:-312}"
cache="$root/build-prebuild/torch-$version-cp$pytag"
build="$root/build-prebuild/build"
dest="$root/.gpu-prebuilt"
export CUDACXX="${CUDACXX:-/usr/local/cuda/bin/nvcc}"
[[ -x "$CUDACXX" ]] || { echo "cuda_prebuild: no nvcc at $CUDACXX (set CUDACXX)" >&2; exit 1; }
# Without a GPU to detect, torch's CMake adds its default arch list, whose compute_50 nvcc 13 rejects.
export TORCH_CUDA_ARCH_LIST="${TORCH_CUDA_ARCH_LIST:-9.0}"

if [[ ! -f "$cache/torch/share/cmake/Torch/TorchConfig.cmake" ]]; then
  mkdir -p "$cache"
  python3 -m pip download -q "torch==$version" --no-deps --only-binary=:all: --python-version "$pytag" \
    --platform manylinux_2_28_x86_64 -d "$cache/wheel"
  # Only what a C++ build links and includes; the Python half of the wheel is not needed.
  (cd "$cache" && unzip -q -o wheel/torch-*.whl 'torch/lib/*' 'torch/include/*' 'torch/share/*' 'torch/version.py')
fi
grep -E "^(__version__|cuda)" "$cache/torch/version.py"

# The carried Debian packages (.device-debs, shared/gpu/fetch-debs.sh), unpacked here as the GPU
# machine unpacks them: with spdlog's and fmt's headers outside /usr/include, CMake puts them on the
# command line ahead of torch's bundled fmt 12, which Debian's spdlog cannot compile with.
deps="$root/build-prebuild/deps"
compgen -G "$root/.device-debs/*.deb" >/dev/null ||
  { echo "cuda_prebuild: no .device-debs/*.deb (bash shared/gpu/fetch-debs.sh .device-debs)" >&2; exit 1; }
mkdir -p "$deps"
for f in "$root"/.device-debs/*.deb; do dpkg -x "$f" "$deps"; done

# The torch folder first in the prefix path: a system LibTorch (Debian's libtorch-dev) must not be
# found instead. --allow-shlib-undefined: the wheel's CUDA libraries (cuDNN, NCCL, libcufile, ...)
# are not here; the GPU machine resolves them at run time. For the same reason the test binaries
# cannot run here, so Catch2 does not list their cases after linking (MDQN_TEST_DISCOVERY=OFF).
# ALE's C++ library, when scripts/build-ale.sh has built it (.deps/ale), links in as well: the GPU
# machine then runs the Atari envs with no Python at all, from the ROMs copied into $dest/roms.
ale=OFF
[[ -f "$root/.deps/ale/lib/cmake/ale/ale-config.cmake" ]] && ale=NATIVE
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  "-DCMAKE_PREFIX_PATH=$cache/torch;$cache/torch/share/cmake;$deps/usr" \
  -DMDQN_WITH_CUDA_OPS=ON -DMDQN_WITH_RENDER=OFF -DMDQN_WITH_ALE=$ale -DMDQN_CUDA_ARCHITECTURES=90 \
  -DCMAKE_EXE_LINKER_FLAGS=-Wl,--allow-shlib-undefined -DMDQN_TEST_DISCOVERY=OFF \
  >"$root/build-prebuild/configure.log" 2>&1 ||
  { tail -30 "$root/build-prebuild/configure.log"; exit 1; }
grep -q "CUDA ops           yes" "$root/build-prebuild/configure.log" ||
  { grep -A12 "configuration summary" "$root/build-prebuild/configure.log"; echo "cuda_prebuild: CUDA ops not enabled" >&2; exit 1; }
ninja -C "$build" -j "${MDQN_JOBS:-$(nproc)}" mdqn mdqn_models_tests mdqn_core_tests mdqn_replay_tests

rm -rf "$dest"
mkdir -p "$dest/tests/models" "$dest/tests/core" "$dest/tests/replay"
strip -o "$dest/mdqn" "$build/mdqn"
strip -o "$dest/tests/models/mdqn_models_tests" "$build/tests/models/mdqn_models_tests"
strip -o "$dest/tests/core/mdqn_core_tests" "$build/tests/core/mdqn_core_tests"
strip -o "$dest/tests/replay/mdqn_replay_tests" "$build/tests/replay/mdqn_replay_tests"
if [[ $ale == NATIVE ]]; then
  roms="$(grep -o 'ROMs from [^)]*' "$root/build-prebuild/configure.log" | sed 's/^ROMs from //')"
  mkdir -p "$dest/roms" && cp "$roms/pong.bin" "$dest/roms/"
fi
git -C "$root" describe --always --dirty >"$dest/commit.txt"
du -sh "$dest"
echo "cuda_prebuild: carry .gpu-prebuilt and run MDQN_PREBUILT=.gpu-prebuilt bash scripts/cuda_device_run.sh tests bench"
