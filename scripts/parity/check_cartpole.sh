#!/usr/bin/env bash
# Live bit parity of CartPole-v1 against the real Gymnasium 1.4 on fresh seeds: 1008 reset draws and
# 180 episodes (random, balancing to the 500-step truncation, masked_velocity, sutton_barto_reward,
# constant pushes, max_episode_steps, reset bounds, steps after termination), every observation,
# state value, reward and flag compared bit for bit. Exits non-zero on any difference.
# Usage: check_cartpole.sh BUILD_DIR [SEED_BASE]   (default: a fresh random seed base)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
tests="$1/tests/envs/mdqn_envs_tests"
[[ -x "$tests" ]] || { echo "check_cartpole: $tests not found (build mdqn_envs_tests first)" >&2; exit 1; }
base="${2:-$(od -An -N4 -tu4 /dev/urandom | tr -d ' ')}"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
echo "cartpole parity: seeds $base..$((base + 999)), action seed $base"
"$root/.venv/bin/python" "$root/scripts/parity/cartpole_traces.py" --out "$tmp/trace.txt" \
  --seed-base "$base" --action-seed "$base" --require-exact
MDQN_CARTPOLE_TRACE="$tmp/trace.txt" "$tests" "[cartpole-live]" --warn NoTests
