#!/usr/bin/env bash
# Racecheck of the CUDA scan kernels' shared-memory tiles, on the CPU: the chunked forward's
# source run on host threads (tests/models/cuda_host_emulation.h: __syncthreads is a barrier of the
# block's threads) under ThreadSanitizer. A missing barrier between staging a B/C tile and reading
# it, or between reading it and restaging it, is a data race here and fails the check.
#
# Usage: scripts/reliability/scan_racecheck.sh [BUILD_DIR]    (default: build; a configured CPU build)
#
# The sequential forward and the backward are left out on purpose: there a row's duplicate lanes
# store the same value into one shared slot in one instruction, well defined on a GPU (one store
# lands, all are equal) but a write-write race between host threads; so they are not race-checked
# here (on a GPU, scripts/cuda_device_run.sh sanitize runs compute-sanitizer memcheck on them).
# ASLR is turned off for the run (setarch -R): older TSan runtimes refuse some randomized layouts.
set -euo pipefail
case "${1:-}" in -h|--help) sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;; esac
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="$(cd "${1:-$root/build}" && pwd)"
t0=$(date +%s)
cmake --build "$build" --target mdqn_scan_racecheck -j "${MDQN_JOBS:-$(nproc)}"
bin="$build/tests/models/mdqn_scan_racecheck"
export TSAN_OPTIONS="halt_on_error=1:exitcode=66"
run=("$bin" "selective_scan cuda emulated: the chunked forward*")
if setarch "$(uname -m)" -R true 2>/dev/null; then run=(setarch "$(uname -m)" -R "${run[@]}"); fi
"${run[@]}"
echo "scan_racecheck.sh: no data race in the emulated chunked forward ($(( $(date +%s) - t0 )) s)"
