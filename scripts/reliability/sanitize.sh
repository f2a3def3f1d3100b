#!/usr/bin/env bash
# AddressSanitizer + UndefinedBehaviorSanitizer build of our code, then its unit tests.
#
# Usage: scripts/reliability/sanitize.sh [--build-only] [BUILD_DIR]    (default BUILD_DIR: build-asan)
#
# One clang tree serves both the sanitizer tests and the libFuzzer harnesses (fuzz.sh), so CI
# compiles the project once more, not twice. Our targets get -fsanitize=address,undefined
# -fno-sanitize-recover=undefined -fno-omit-frame-pointer (MDQN_SANITIZE, cmake/Warnings.cmake);
# LibTorch, yaml-cpp, Box2D are Debian's uninstrumented builds, so errors inside them are found only
# where our code hands them bad memory.
#
# Reduced set, by choice (CI runs on 2 cores, and ASan makes LibTorch-heavy code ~3x slower):
#  - ALE (Atari) and OpenCV rendering are off in this tree: ALE runs an embedded CPython that ASan
#    cannot see into, and both are thin wrappers whose tests are about pixels, not memory.
#  - every test case of the core, replay, models, envs and experiments binaries runs except those
#    tagged [parity] and [bench] (upstream comparisons and timings; the normal build runs them).
# Runtime options (each one is needed because a library we do not build is uninstrumented):
#  - detect_leaks=0: LibTorch and CPython-free Debian libraries keep process-lifetime allocations
#    (operator registries, OpenBLAS thread buffers) that LeakSanitizer reports as leaks at exit;
#    they are not ours and not fixable here.
#  - new_delete_type_mismatch=0: LibTorch (built without sized-deallocation) frees some of its own
#    objects with a different size than allocated; reported inside libtorch_cpu frames only.
#  - alloc_dealloc_mismatch is left ON: our code must never mix malloc/delete.
#  - UBSAN halt_on_error=1, print_stacktrace=1: any undefined behaviour fails the test.
set -euo pipefail
usage() { sed -n '2,4p' "$0" | sed 's/^# \{0,1\}//'; }
build_only=0
args=()
for a in "$@"; do
  case "$a" in
    -h|--help) usage; exit 0 ;;
    --build-only) build_only=1 ;;
    -*) echo "sanitize.sh: unknown option $a" >&2; usage >&2; exit 2 ;;
    *) args+=("$a") ;;
  esac
done
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${args[0]:-$root/build-asan}"
jobs="${MDQN_JOBS:-$(nproc)}"
t0=$(date +%s)

if ! command -v clang++ >/dev/null; then
  echo "sanitize.sh: clang++ not found (scripts/setup-deps.sh installs clang)" >&2
  exit 1
fi
if [[ ! -f "$build/build.ninja" ]]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" \
    -DMDQN_SANITIZE=address,undefined -DMDQN_BUILD_TESTS=ON -DMDQN_BUILD_FUZZERS=ON \
    -DMDQN_WITH_ALE=OFF -DMDQN_WITH_RENDER=OFF -DMDQN_WITH_CUDA_OPS=OFF >/dev/null
fi
cmake --build "$build" -j "$jobs" --target mdqn mdqn_config_tests mdqn_core_tests mdqn_replay_tests mdqn_models_tests \
  mdqn_envs_tests mdqn_experiments_tests mdqn_config_fuzz mdqn_summary_fuzz
echo "sanitize.sh: build took $(( $(date +%s) - t0 )) s"
[[ $build_only == 1 ]] && exit 0

export ASAN_OPTIONS="detect_leaks=0:new_delete_type_mismatch=0:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
t1=$(date +%s)
# Catch2 tags are not ctest labels, so each test binary runs directly with a tag filter, as many
# binaries at once as there are cores; each prints its own failures.
filter='~[parity]~[bench]~[.]'
printf '%s\n' config core replay models envs experiments |
  xargs -P "$jobs" -I{} bash -c 'cd "$1/tests/$2" && ./mdqn_$2_tests "$3" >"$1/asan-$2.log" 2>&1 \
    && echo "sanitize.sh: mdqn_$2_tests passed ($(tail -n 2 "$1/asan-$2.log" | tr -s "\n" " "))" \
    || { echo "sanitize.sh: mdqn_$2_tests FAILED:"; tail -n 80 "$1/asan-$2.log"; exit 1; }' _ "$build" {} "$filter"
echo "sanitize.sh: ASan+UBSan unit tests passed in $(( $(date +%s) - t1 )) s (total $(( $(date +%s) - t0 )) s)"
