#!/usr/bin/env bash
# Time-boxed libFuzzer runs of the config and summary.json parsers (tests/fuzz/).
#
# Usage: scripts/reliability/fuzz.sh [BUILD_DIR] [SECONDS]    (defaults: build-asan, 60 per harness)
#
# BUILD_DIR is a tree configured by sanitize.sh (clang, MDQN_BUILD_FUZZERS=ON). Seeds: every YAML
# of experiments/configs for the config harness, tests/fuzz/corpus_summary for summary.json. The
# corpora grow in a temp folder (removed); a crash, sanitizer report, leak of an unexpected
# exception (the harnesses abort on those) or a timeout fails the run and keeps the reproducer in
# BUILD_DIR/fuzz-artifacts/.
# The mutation sequence is seeded (MDQN_FUZZ_SEED, default 1; 0 = a random seed each run) so that a
# CI run explores the same inputs every time and a failure there reproduces; at most MDQN_FUZZ_RUNS
# inputs (default 100000, about 50 s per harness on the 2-core VM) within SECONDS.
set -euo pipefail
case "${1:-}" in -h|--help) sed -n '2,4p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;; esac
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build="${1:-$root/build-asan}"
secs="${2:-60}"
seed="${MDQN_FUZZ_SEED:-1}"
runs="${MDQN_FUZZ_RUNS:-100000}"
for t in mdqn_config_fuzz mdqn_summary_fuzz; do
  if [[ ! -x "$build/tests/fuzz/$t" ]]; then
    echo "fuzz.sh: $build/tests/fuzz/$t missing (build it with scripts/reliability/sanitize.sh --build-only)" >&2
    exit 1
  fi
done
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/config" "$work/summary" "$build/fuzz-artifacts"
cp "$root"/experiments/configs/*.yaml "$work/config/"
cp "$root"/tests/fuzz/corpus_summary/* "$work/summary/"
export ASAN_OPTIONS="detect_leaks=0:abort_on_error=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
for h in config summary; do
  log="$work/$h.log"
  if ! "$build/tests/fuzz/mdqn_${h}_fuzz" -max_total_time="$secs" -seed="$seed" -runs="$runs" -timeout=10 -rss_limit_mb=2048 \
       -artifact_prefix="$build/fuzz-artifacts/${h}-" "$work/$h" >"$log" 2>&1; then
    tail -n 60 "$log"
    echo "fuzz.sh: mdqn_${h}_fuzz FAILED (reproducer in $build/fuzz-artifacts/)"
    exit 1
  fi
  echo "fuzz.sh: mdqn_${h}_fuzz: $(grep -E '^Done [0-9]+ runs' "$log") ($(ls "$work/$h" | wc -l) corpus files), no crash"
done
