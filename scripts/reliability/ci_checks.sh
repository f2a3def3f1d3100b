#!/usr/bin/env bash
# The reliability checks of CI (issue 12; docs/reliability.md), timed step by step.
#
# Usage: scripts/reliability/ci_checks.sh [BUILD_DIR]    (default: build; must hold a built mdqn)
#
#  1. config_fuzz.py against BUILD_DIR/mdqn: every generated malformed config exits 2 cleanly
#  2. determinism.py: identical results across processes and --jobs 1/2, seeds differ
#  3. soak.py --kills 5: kill-and-resume of a small sweep equals the uninterrupted sweep
#  3b. restart_check.py: a sweep stopped with SIGTERM and rerun, and a second writer of a run directory
#  4. sanitize.sh: ASan+UBSan build (clang, build-asan/) and its unit tests
#  5. config_fuzz.py --every 4 against the ASan mdqn (a quarter of the cases, for time)
#  6. fuzz.sh: 60 s of libFuzzer per harness (config YAML, summary.json)
#  7. scan_racecheck.sh: ThreadSanitizer over the CUDA chunked forward run on host threads
# MDQN_SANITIZE_CHECKS=0 skips 4-7 (says so); nothing else is skippable.
set -euo pipefail
case "${1:-}" in -h|--help) sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;; esac
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="$(cd "${1:-$root/build}" && pwd)"
asan="${MDQN_ASAN_BUILD_DIR:-$root/build-asan}"
here="$root/scripts/reliability"
py=python3
[[ -x "$root/.venv/bin/python" ]] && py="$root/.venv/bin/python"
t_all=$(date +%s)
step() {
  local name="$1"; shift
  local t0=$(date +%s)
  echo "-- reliability: $name"
  "$@"
  echo "-- reliability: $name took $(( $(date +%s) - t0 )) s"
}
step "config fuzzing (normal build)" "$py" "$here/config_fuzz.py" "$build/mdqn"
step "determinism" "$py" "$here/determinism.py" "$build/mdqn"
step "kill-and-resume soak (5 kills)" "$py" "$here/soak.py" "$build/mdqn" --kills 5
step "SIGTERM of a sweep, rerun, second writer" "$py" "$here/restart_check.py" "$build/mdqn"
if [[ "${MDQN_SANITIZE_CHECKS:-1}" == 0 ]]; then
  echo "-- reliability: SKIPPED the sanitizer build, its tests, libFuzzer and the racecheck (MDQN_SANITIZE_CHECKS=0)"
else
  step "ASan+UBSan build and unit tests" bash "$here/sanitize.sh" "$asan"
  step "config fuzzing (ASan build, every 4th case)" env ASAN_OPTIONS=detect_leaks=0:new_delete_type_mismatch=0 \
    "$py" "$here/config_fuzz.py" "$asan/mdqn" --every 4
  step "libFuzzer (60 s per harness)" bash "$here/fuzz.sh" "$asan" 60
  step "racecheck of the CUDA kernels' shared-memory tiles (TSan, emulated)" bash "$here/scan_racecheck.sh" "$build"
fi
echo "-- reliability: all checks passed in $(( $(date +%s) - t_all )) s"
