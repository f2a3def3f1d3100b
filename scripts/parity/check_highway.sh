#!/usr/bin/env bash
# Live differential check of highway-fast-v0 against the real highway-env 1.12.1 (200 fresh-seed
# episodes over 5 policies; exits non-zero on any mismatch). Usage: check_highway.sh BUILD_DIR
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
exec "$root/.venv/bin/python" "$root/scripts/parity/highway_live_diff.py" --build "$1"
