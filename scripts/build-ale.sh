#!/usr/bin/env bash
# Builds ALE's own C++ library (the emulator behind ale-py, no Python in it) from ale-py's source
# release on PyPI into .deps/ale, where cmake/Ale.cmake finds it. With it the Atari envs call the
# emulator directly: no embedded CPython, so a population's Atari envs step in parallel on the
# trainer's threads instead of taking turns for the Python lock. ROMs are not part of the library;
# the build finds them in the venv's ale-py (ale_py/roms), which scripts/setup-deps.sh installs.
# Idempotent: a finished build of the pinned version is kept.
# Usage: scripts/build-ale.sh [prefix, default .deps/ale]   (MDQN_JOBS: build jobs, default nproc)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
prefix="${1:-$root/.deps/ale}"
# The same release as the venv's ale-py wheel (scripts/requirements.txt): the two emulate alike,
# which tests/envs/atari_env_test.cpp checks against traces recorded through ale-py.
version=0.12.1
sha256=c503d574c5983e1063b451201ccb779d935919c0f6bf116fb0f4f8aa4c86d249
stamp="$prefix/.mdqn-ale-$version"
if [[ -f "$stamp" ]]; then
  echo "build-ale: ALE $version already in $prefix"
  exit 0
fi

work="$root/build-ale"
mkdir -p "$work"
archive="$work/ale_py-$version.tar.gz"
if [[ ! -f "$archive" ]] || ! echo "$sha256  $archive" | sha256sum -c --quiet 2>/dev/null; then
  # PyPI's simple index (PEP 503) names the source archive's URL; `pip download` cannot fetch an
  # sdist without building its metadata, which needs ale-py's build tools.
  index="${PIP_INDEX_URL:-https://pypi.org/simple}"
  url="$(curl -fsSL "${index%/}/ale-py/" | grep -o "https://[^\"#]*/ale_py-$version\.tar\.gz" | head -1)" ||
    { echo "build-ale: cannot read ${index%/}/ale-py/" >&2; exit 1; }
  [[ -n "$url" ]] || { echo "build-ale: ${index%/}/ale-py/ lists no ale_py-$version.tar.gz" >&2; exit 1; }
  curl -fsSL -o "$archive.part" "$url"
  mv "$archive.part" "$archive"
fi
echo "$sha256  $archive" | sha256sum -c --quiet ||
  { echo "build-ale: $archive does not have the pinned sha256 $sha256" >&2; rm -f "$archive"; exit 1; }

src="$work/ale_py-$version"
rm -rf "$src" "$work/build"
tar xzf "$archive" -C "$work"
# The C++ library alone: no Python module (BUILD_PYTHON_LIB), no SDL window or sound. ALE's Release
# build compiles to GCC's LTO bytecode, which clang (the sanitizer builds) cannot link; its
# RelWithDebInfo build does not, so that one is used, with Release's optimisation and no debug info.
cmake -S "$src" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O3 -DNDEBUG" -DCMAKE_INSTALL_PREFIX="$prefix" \
  -DBUILD_CPP_LIB=ON -DBUILD_PYTHON_LIB=OFF -DSDL_SUPPORT=OFF -DBUILD_VECTOR_LIB=OFF >"$work/configure.log" 2>&1 ||
  { tail -20 "$work/configure.log"; exit 1; }
cmake --build "$work/build" -j "${MDQN_JOBS:-$(nproc)}" >"$work/build.log" 2>&1 ||
  { grep -E "error|FAILED" "$work/build.log" | head -20; exit 1; }
rm -rf "$prefix"
cmake --install "$work/build" >"$work/install.log" 2>&1 || { tail -20 "$work/install.log"; exit 1; }
touch "$stamp"
rm -rf "$src" "$work/build"
echo "build-ale: ALE $version installed in $prefix"
