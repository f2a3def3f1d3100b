#!/usr/bin/env python3
"""CPU determinism of `mdqn sweep` / `mdqn train` across processes and --jobs values.

Usage: determinism.py MDQN_BINARY [--steps S] [--work DIR] [--keep]

Checks, on a 2 models x 2 seeds sweep of small networks (sweep_util.py):
  1. the sweep run with --jobs 2 and again with --jobs 1 (other processes, other scheduling)
     gives byte-identical summary.json and metrics.csv for every run (wall-clock fields masked);
  2. `mdqn train` of one run's config.yaml in a fresh process gives that run's metrics.csv again;
  3. different seeds of the same model give different metrics.csv (the seed is really used).
Exit status 0 when all hold, 1 otherwise.
"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import sweep_util as su  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("binary")
    ap.add_argument("--steps", type=int, default=1500)
    ap.add_argument("--work")
    ap.add_argument("--keep", action="store_true")
    a = ap.parse_args()
    binary = os.path.abspath(a.binary)
    work = a.work or tempfile.mkdtemp(prefix="mdqn-determinism-")
    os.makedirs(work, exist_ok=True)
    sweep = os.path.join(work, "soak.yaml")
    su.write_sweep(sweep, a.steps, checkpoint_every=0)
    j2, j1 = os.path.join(work, "jobs2"), os.path.join(work, "jobs1")
    for d in (j2, j1):
        shutil.rmtree(d, ignore_errors=True)
    su.run_sweep(binary, sweep, j2, 2)
    su.run_sweep(binary, sweep, j1, 1)
    failures = [f"--jobs 2 vs --jobs 1: {d}" for d in su.compare_runs(j2, j1)]
    runs = su.run_dirs(j2)
    if len(runs) != 4:
        failures.append(f"expected 4 runs, found {len(runs)}")

    # A fresh `mdqn train` process on the resolved config of one run.
    one = runs[0]
    solo = os.path.join(work, "solo")
    shutil.rmtree(solo, ignore_errors=True)
    subprocess.run([binary, "train", os.path.join(one, "config.yaml"), "--run-dir", solo, "--quiet"], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    if su.masked_csv(os.path.join(solo, "metrics.csv")) != su.masked_csv(os.path.join(one, "metrics.csv")):
        failures.append(f"mdqn train of {os.path.basename(one)}/config.yaml: metrics.csv differs from the sweep's")
    if su.masked_json(os.path.join(solo, "summary.json")) != su.masked_json(os.path.join(one, "summary.json")):
        failures.append(f"mdqn train of {os.path.basename(one)}/config.yaml: summary.json differs from the sweep's")

    # Different seeds must differ.
    for model in ("mamba", "dqn"):
        s0 = [d for d in runs if f"__{model}__" in d and d.endswith("seed0")]
        s1 = [d for d in runs if f"__{model}__" in d and d.endswith("seed1")]
        if s0 and s1 and su.masked_csv(os.path.join(s0[0], "metrics.csv")) == su.masked_csv(
                os.path.join(s1[0], "metrics.csv")):
            failures.append(f"{model}: seeds 0 and 1 gave identical metrics.csv")

    for f in failures:
        print(f"determinism: FAIL {f}")
    if failures:
        print(f"determinism: work folder kept: {work}")
        return 1
    print(f"determinism: passed: 4 runs x {a.steps} steps identical with --jobs 2 and --jobs 1 and in a fresh "
          "`mdqn train` process; seeds 0 and 1 differ for both models")
    if not a.keep and not a.work:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
