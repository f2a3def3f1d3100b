#!/usr/bin/env bash
# End-to-end check of `mdqn export` and `mdqn eval`: a tiny highway run per encoder kind, exported,
# evaluated with the exported file, then loaded by stock PyTorch (scripts/check_export.py).
# Usage: scripts/export_checks.sh BUILD_DIR   (skips the Python part when python3-torch is missing)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mdqn="${1:?usage: export_checks.sh BUILD_DIR}/mdqn"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
policies=()
for enc in dqn lstm transformer mamba; do
  "$mdqn" --log-level warn train "$root/experiments/configs/highway.yaml" --quiet --out "$tmp" \
    --set run.name="$enc" --set model.encoder="$enc" --set run.total_steps=250 --set run.eval_every=0 \
    --set run.eval_episodes=1 --set run.checkpoint_every=0 --set model.d_model=32 \
    --set model.embedding.hidden=[32] --set model.mamba.d_state=8 --set agent.sequence_length=4 \
    --set agent.batch_size=16 --set agent.learning_starts=100 >/dev/null
  "$mdqn" export "$tmp/$enc" --out "$tmp/$enc.pt"
  "$mdqn" eval --policy "$tmp/$enc.pt" --episodes 2 --seed 5
  policies+=("$tmp/$enc.pt")
done
if /usr/bin/python3 -c "import torch" 2>/dev/null; then
  /usr/bin/python3 "$root/scripts/check_export.py" --env highway-fast-v0 "${policies[@]}"
else
  echo "export_checks: python3-torch not installed, skipping the torch.jit.load check"
fi
echo "export_checks: ok"
