#!/usr/bin/env bash
# Installs dependencies, builds mamba-dqn, and runs the default experiment (experiments/configs/quick.yaml):
# a small highway-fast-v0 sweep whose table and plots show at the end where the results are.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash scripts/setup-deps.sh
bash scripts/build.sh
out="${MDQN_OUT:-results}"
jobs="${MDQN_JOBS:-$(nproc)}"
echo "== running the default experiment (experiments/configs/quick.yaml, $jobs parallel runs) =="
build/mdqn sweep experiments/configs/quick.yaml --out "$out" --jobs "$jobs"
echo "== result tables =="
build/mdqn table "$out/quick"
echo "== plots =="
.venv/bin/python scripts/plot_curves.py "$out/quick"
echo
echo "Done. Results are in $out/quick/:"
echo "  runs/*/metrics.csv, runs/*/summary.json   per-run curves and scores"
echo "  tables/                                    paper-format tables (Markdown, CSV, LaTeX)"
echo "  plots/                                     learning curves (PNG)"
