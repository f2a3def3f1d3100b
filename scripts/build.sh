#!/usr/bin/env bash
# Configures (once) and builds mamba-dqn into build/ with Ninja. Extra arguments go to cmake's
# configure step, e.g. scripts/build.sh -DMDQN_WITH_RENDER=OFF.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${MDQN_BUILD_DIR:-$root/build}"
jobs="${MDQN_JOBS:-$(nproc)}"
if [[ ! -f "$build/build.ninja" || $# -gt 0 ]]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE="${MDQN_BUILD_TYPE:-Release}" "$@"
fi
cmake --build "$build" -j "$jobs"
