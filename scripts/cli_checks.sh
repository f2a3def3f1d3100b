#!/usr/bin/env bash
# End-to-end checks of the mdqn binary as a user runs it: help, version, config errors and exit codes.
set -uo pipefail
mdqn="${1:?usage: cli_checks.sh path/to/mdqn}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
passed=0
failed=0
check() {  # check NAME EXPECTED_RC COMMAND... ; output in $tmp/out
  local name="$1" want="$2"
  shift 2
  "$@" >"$tmp/out" 2>&1
  local rc=$?
  if [[ $rc -eq $want ]]; then
    passed=$((passed + 1))
  else
    failed=$((failed + 1))
    echo "FAILED: $name (exit $rc, expected $want)"
    sed 's/^/    /' "$tmp/out"
  fi
}
contains() {  # contains NAME TEXT : the last output contains TEXT
  if grep -qF -- "$2" "$tmp/out"; then passed=$((passed + 1)); else
    failed=$((failed + 1)); echo "FAILED: $1: output lacks '$2'"; sed 's/^/    /' "$tmp/out"; fi
}

check "mdqn --help" 0 "$mdqn" --help
contains "help lists config" "config"
check "mdqn version" 0 "$mdqn" version
contains "version reports BLAS" "BLAS"
check "no subcommand is an error" 2 "$mdqn"
check "unknown subcommand" 2 "$mdqn" frobnicate

for f in "$root"/experiments/configs/*.yaml; do
  check "config check $(basename "$f")" 0 "$mdqn" config check "$f"
done

cat >"$tmp/three.yaml" <<'YAML'
agent:
  lr: -0.1
  batch_sise: 64
model:
  encoder: gru
YAML
check "three mistakes exit 2" 2 "$mdqn" config check "$tmp/three.yaml"
contains "mistake 1 with file:line" "three.yaml:2: agent.lr: expected"
contains "mistake 2 with file:line" "three.yaml:3: agent.batch_sise: unknown key"
contains "mistake 3 with file:line" "three.yaml:5: model.encoder: expected one of {dqn, lstm, transformer, mamba}, got 'gru'"
contains "count of problems" "3 problems found"
check "bad --set" 2 "$mdqn" config check "$root/experiments/configs/highway.yaml" --set agent.gamma=2
contains "bad --set named" "--set agent.gamma=2: agent.gamma: expected a number in [0, 1], got '2'"
check "missing file" 2 "$mdqn" config check "$tmp/nope.yaml"
contains "missing file named" "nope.yaml: cannot open file"

check "rollout heuristic" 0 "$mdqn" rollout --env LunarLander-v3 --policy heuristic --episodes 5 --seed 0
contains "rollout prints returns" "return: mean"
check "rollout: no heuristic for highway" 2 "$mdqn" rollout --env highway-fast-v0 --policy heuristic --episodes 1
check "rollout: bad --option" 2 "$mdqn" rollout --env highway-fast-v0 --policy random --episodes 1 --option lanes_count
contains "bad --option named" "--option: expected KEY=VALUE, got 'lanes_count'"
check "rollout: unknown env option" 2 "$mdqn" rollout --env highway-fast-v0 --policy random --episodes 1 --option lanes_cont=3
contains "unknown option named" "lanes_cont"

check "bench: unknown --model" 2 "$mdqn" bench train --model gru --quick
contains "bad --model named" "--model: gru not in {dqn,lstm,transformer,mamba}"
# Reported before the GPU check, so a machine without one sees it too.
check "bench train-cuda: unknown --env" 2 "$mdqn" bench train-cuda --env nope --quick
contains "bad --env named" "unknown env id 'nope'"

echo "cli checks: $passed passed, $failed failed"
[[ $failed -eq 0 ]]
