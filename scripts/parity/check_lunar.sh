#!/usr/bin/env bash
# Statistical parity of LunarLander-v3 against live Gymnasium 1.4 (heuristic, random, no-op over the same
# seeds; exits non-zero on a failed comparison). Usage: check_lunar.sh BUILD_DIR
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
exec "$root/.venv/bin/python" "$root/scripts/parity/lunar_parity.py" --tests "$1/tests/envs/mdqn_envs_tests" --mdqn "$1/mdqn"
