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
contains "version reports the ALE backend" "ALE       "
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
  encoder: s4
YAML
# The registered encoder kinds, in the registry's order (models/encoders/kinds.def).
kinds="$("$mdqn" config encoders | awk '{print $1}' | paste -sd, -)"
check "three mistakes exit 2" 2 "$mdqn" config check "$tmp/three.yaml"
contains "mistake 1 with file:line" "three.yaml:2: agent.lr: expected"
contains "mistake 2 with file:line" "three.yaml:3: agent.batch_sise: unknown key"
contains "mistake 3 with file:line" "three.yaml:5: model.encoder: expected one of {${kinds//,/, }}, got 's4'"
contains "count of problems" "3 problems found"
check "config encoders" 0 "$mdqn" config encoders --json
contains "encoders JSON is scripts/encoder_kinds.json" "$(cat "$root/scripts/encoder_kinds.json")"
check "config fields" 0 "$mdqn" config fields
contains "fields table has the Mamba state size" "| \`model.mamba.d_state\` | int | \`32\` | 1..256 |"
contains "fields table has the run seed" "| \`run.seed\` | int | \`0\` |"
# Each section's table in docs/configuration.md is `mdqn config fields SECTION`, between its markers.
for section in run model replay agent; do  # env: per id, below
  if diff <(sed -n "/<!-- begin: mdqn config fields $section -->/,/<!-- end: mdqn config fields $section -->/p" \
              "$root/docs/configuration.md" | sed '1d;$d') <("$mdqn" config fields "$section") >/dev/null; then
    passed=$((passed + 1))
  else
    failed=$((failed + 1)); echo "FAILED: docs/configuration.md's $section table differs from 'mdqn config fields $section'"
  fi
done
# Each env's option table in docs/envs.md is `mdqn config fields env --id ID` (ids this build registers).
for id in $(sed -n 's/^<!-- begin: mdqn config fields env \(.*\) -->$/\1/p' "$root/docs/envs.md"); do
  if ! "$mdqn" config fields env --id "$id" >/dev/null 2>&1; then echo "cli checks: $id is not built here, its table is not compared"; continue; fi
  if diff <(sed -n "\|<!-- begin: mdqn config fields env $id -->|,\|<!-- end: mdqn config fields env $id -->|p" \
              "$root/docs/envs.md" | sed '1d;$d') <("$mdqn" config fields env --id "$id") >/dev/null; then
    passed=$((passed + 1))
  else
    failed=$((failed + 1)); echo "FAILED: docs/envs.md's $id options table differs from 'mdqn config fields env --id $id'"
  fi
done
check "config fields --id needs env" 2 "$mdqn" config fields run --id CartPole-v1
check "config fields of an unknown section" 2 "$mdqn" config fields envs
contains "unknown section named" "envs"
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

check "bench: unknown --model" 2 "$mdqn" bench train --model s4 --quick
contains "bad --model named" "--model: s4 not in {$kinds}"
# Reported before the GPU check, so a machine without one sees it too.
check "bench train-cuda: unknown --env" 2 "$mdqn" bench train-cuda --env nope --quick
contains "bad --env named" "unknown env id 'nope'"

# Populations (docs/population.md): several CONFIGs train as one population; bad mixes are refused.
quick="$root/experiments/configs/quick.yaml"
cfg="$root/experiments/configs/highway.yaml"
tiny=(--set run.total_steps=60 --set agent.learning_starts=30 --set agent.batch_size=8 --set run.eval_episodes=1
      --set run.checkpoint_every=0 --set run.summary_from_step=0 --set model.encoder=dqn --set run.out_dir="$tmp/pop")
check "train: one --run-dir for two CONFIGs" 2 "$mdqn" train "$cfg" "$cfg" --run-dir "$tmp/x" "${tiny[@]}"
contains "run-dir count named" "1 --run-dir for 2 CONFIGs"
check "train: two CONFIGs into one folder" 2 "$mdqn" train "$cfg" "$cfg" "${tiny[@]}"
contains "same folder named" "write to the same run directory"
check "train: a population of two" 0 "$mdqn" train "$cfg" "$cfg" --run-dir "$tmp/p1" --run-dir "$tmp/p2" "${tiny[@]}" --quiet
contains "population reports both runs" "results: $tmp/p2/summary.json"
# mdqn rescore (docs/statistics.md, "Score metrics"): a run the trainer wrote stays as it is; bad input
# exits 2 naming the file, and no summary.json changes.
check "rescore: a finished run" 0 "$mdqn" rescore "$tmp/p1"
contains "rescore leaves a fresh run unchanged" "1 run(s) rescored (0 added, 0 updated, 1 unchanged)"
check "rescore: neither a run nor a sweep" 2 "$mdqn" rescore "$root/experiments"
contains "neither named" "experiments: neither a run directory nor a sweep directory"
cp -r "$tmp/p2" "$tmp/r2" && rm "$tmp/r2/config.yaml"
check "rescore: a run without config.yaml" 2 "$mdqn" rescore "$tmp/p1" "$tmp/r2"
contains "missing config named" "r2/config.yaml: missing"
cp -r "$tmp/p2" "$tmp/r3" && echo "x1,1,2,1,10,,,1,0.4,100" >>"$tmp/r3/metrics.csv"
cp "$tmp/r3/summary.json" "$tmp/r3.before"
check "rescore: a malformed metrics.csv row" 2 "$mdqn" rescore "$tmp/r3"
contains "bad row named with its line" "r3/metrics.csv:$(wc -l <"$tmp/r3/metrics.csv"): column 'step': expected an integer, got 'x1'"
check "rescore: no file changed" 0 cmp "$tmp/r3.before" "$tmp/r3/summary.json"
printf 'include: %s\nrun:\n  seed: 7\nagent:\n  gamma: 0.9\n' "$cfg" >"$tmp/other.yaml"
check "train: incompatible runs are refused" 2 "$mdqn" train "$cfg" "$tmp/other.yaml" --run-dir "$tmp/q1" \
  --run-dir "$tmp/q2" "${tiny[@]}"
contains "differing key named" "they differ in agent.gamma: 0.8"
check "sweep: --population 0" 2 "$mdqn" sweep "$quick" --population 0 --dry-run
contains "bad --population named" "--population: expected auto, 1 or a population size N >= 1, got '0'"
check "sweep: --dry-run shows the populations" 0 "$mdqn" sweep "$quick" --dry-run --out "$tmp/sw"
contains "dry run groups" "9 runs, 0 complete; the rest in 5 process(es) (--population auto):"
check "sweep: --population auto on CUDA" 0 "$mdqn" sweep "$quick" --dry-run --out "$tmp/sw" --set run.device=cuda
contains "cuda dry run groups" "9 runs, 0 complete; the rest in 3 process(es) (--population auto):"
check "sweep: --population 1" 0 "$mdqn" sweep "$quick" --dry-run --out "$tmp/sw" --population 1
contains "one process per run" "the rest in 9 process(es)"
check "sweep: --only with an unknown key" 2 "$mdqn" sweep "$quick" --dry-run --out "$tmp/sw" --only modle=dqn
contains "bad --only key named" "--only modle=dqn: unknown key 'modle'; expected one of model, variant, clip, seed"
check "sweep: --only with a value no run has" 2 "$mdqn" sweep "$quick" --dry-run --out "$tmp/sw" --only model=dqn,lstm
contains "bad --only value named" "--only model=dqn,lstm: no run of sweep quick has model 'lstm'"
# A sweep folder missing one of its expected runs: `mdqn table` names it and writes nothing.
mkdir -p "$tmp/tab/runs/e__m__full__clip0.5__seed0"
printf '{"env": "e", "model": "m", "variant": "full", "clip": 0.5, "seed": 0, "steps": 10, "metrics": {"mean_smoothed_return": 1}}\n' \
  >"$tmp/tab/runs/e__m__full__clip0.5__seed0/summary.json"
printf 'e__m__full__clip0.5__seed0\ne__m__full__clip0.5__seed1\n' >"$tmp/tab/expected_runs.txt"
check "table: a missing run is refused" 1 "$mdqn" table "$tmp/tab" --reference m:0.5 --quiet
contains "missing run named" "1 of 2 runs not complete: 1 missing (no run folder): e__m__full__clip0.5__seed1"
check "table: --allow-incomplete says so" 0 "$mdqn" table "$tmp/tab" --reference m:0.5 --quiet --allow-incomplete
contains "incomplete line" "incomplete: 1 of 2 runs (1 missing)"
check "bench population: --graph needs cuda" 2 "$mdqn" bench population --graph --quick
contains "graph flag named" "--graph needs --device cuda"
# The benchmarks (experiments/bench/): the heavy shapes sit behind --large, documented in --help.
check "bench scan --help" 0 "$mdqn" bench scan --help
contains "bench scan names --large" "--large"
check "bench population --help" 0 "$mdqn" bench population --help
contains "bench population names --large" "--large"
check "bench all: --large without --full" 2 "$mdqn" bench all --large
contains "large needs full named" "--large needs --full"
check "bench blas --json" 0 "$mdqn" bench blas --quick --json "$tmp/bench.json"
check "bench blas wrote its JSON" 0 grep -q '"benchmarks"' "$tmp/bench.json"

echo "cli checks: $passed passed, $failed failed"
[[ $failed -eq 0 ]]
