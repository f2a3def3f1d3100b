#!/usr/bin/env python3
"""Kill-and-resume soak test of `mdqn sweep` (CPU).

Usage: soak.py MDQN_BINARY [--kills N] [--steps S] [--checkpoint-every C] [--jobs J] [--seed R]
               [--work DIR] [--keep]

Runs a 2 models x 2 seeds sweep once without interruption (the reference), then the same sweep
into a second folder, SIGKILLing its whole process group (the sweep and its `mdqn train`
children) N times and restarting it after each kill, then once more to completion. Kill moments
cycle through four kinds:
  random      a random moment, spread over the remaining work (estimated from the checkpoints);
  checkpoint  as soon as some run has a checkpoint.new/ folder (a checkpoint is being written);
  final       as soon as some run has model.pt but no summary.json yet (final model and summary
              being written), or a summary.json whose checkpoint/ is not removed yet;
  startup     0-300 ms after the start (config.yaml and sweep.yaml writes, process start).
If the sweep completes before all N kills have landed, that result is checked the same way and the
killed sweep starts over for the kills still to come.
Passes when every summary.json and metrics.csv equals the reference byte for byte (wall-clock
fields masked: `sps` and `wall_seconds`, see sweep_util.py) and no temp or partial file is left.
Exit status 0 on success, 1 on a mismatch or leftover, 2 on bad usage.
"""
import argparse
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import sweep_util as su  # noqa: E402

KINDS = ["random", "checkpoint", "final", "startup"]


def progress(out, steps):
    """Fraction of the sweep's steps that a restart would not redo (complete runs + checkpoints)."""
    dirs = su.run_dirs(out)
    if not dirs:
        return 0.0
    done = 0.0
    for d in dirs:
        if os.path.exists(os.path.join(d, "summary.json")):
            done += 1
            continue
        try:
            with open(os.path.join(d, "checkpoint", "state.txt")) as f:
                f.readline()
                done += int(f.readline().split()[0]) / steps
        except (OSError, ValueError, IndexError):
            pass
    return done / 4


def moment(out):
    """What the sweep is doing right now, as seen from its files."""
    for d in su.run_dirs(out):
        if os.path.isdir(os.path.join(d, "checkpoint.new")):
            return "checkpoint"
        has_summary = os.path.exists(os.path.join(d, "summary.json"))
        if os.path.exists(os.path.join(d, "model.pt")) and not has_summary:
            return "final"
        if has_summary and os.path.isdir(os.path.join(d, "checkpoint")):
            return "final"
    return "other"


def one_session(a, out, kind, rng, t_ref, remaining_kills):
    """Starts the sweep, kills it at a moment of `kind`; returns (landed, observed moment, seconds)."""
    p = subprocess.Popen(su.sweep_cmd(a.binary, a.sweep, out, a.jobs), stdout=subprocess.DEVNULL,
                         stderr=subprocess.DEVNULL, start_new_session=True)
    t0 = time.time()
    remaining = max(0.05, t_ref * (1 - progress(out, a.steps)))
    if kind == "startup":
        deadline = t0 + rng.uniform(0.0, 0.3)
    else:  # targeted kinds fall back to a random moment if their moment does not come in time
        deadline = t0 + rng.uniform(0.1, 1.0) * remaining / max(1, remaining_kills) * 1.5
    seen = "other"
    while p.poll() is None:
        now = time.time()
        if kind in ("checkpoint", "final"):
            seen = moment(out)
            if seen == kind or now > t0 + remaining:
                break
        elif now >= deadline:
            break
        time.sleep(0.001)
    if kind not in ("checkpoint", "final"):
        seen = moment(out)
    landed = p.poll() is None
    if landed:
        os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    return landed, seen, time.time() - t0


def matches_reference(ref, killed, work):
    """Prints each mismatch with the reference and each temp or partial file left; True if none."""
    bad = [f"MISMATCH {d}" for d in su.compare_runs(ref, killed)]
    bad += [f"LEFTOVER {f}" for f in su.leftovers(killed)]
    for b in bad:
        print(f"soak: {b}")
    if bad:
        print(f"soak: FAILED (work folder kept: {work})")
    return not bad


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("binary")
    ap.add_argument("--kills", type=int, default=20)
    ap.add_argument("--steps", type=int, default=3000, help="env steps per run")
    ap.add_argument("--checkpoint-every", type=int, default=250)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1, help="seeds the kill moments")
    ap.add_argument("--work", help="working folder (default: a temp folder, removed on success)")
    ap.add_argument("--keep", action="store_true")
    a = ap.parse_args()
    a.binary = os.path.abspath(a.binary)
    work = a.work or tempfile.mkdtemp(prefix="mdqn-soak-")
    os.makedirs(work, exist_ok=True)
    a.sweep = os.path.join(work, "soak.yaml")
    su.write_sweep(a.sweep, a.steps, a.checkpoint_every)
    ref, killed = os.path.join(work, "reference"), os.path.join(work, "killed")
    for d in (ref, killed):
        shutil.rmtree(d, ignore_errors=True)
    t0 = time.time()
    su.run_sweep(a.binary, a.sweep, ref, a.jobs)
    t_ref = time.time() - t0
    print(f"soak: reference sweep (4 runs x {a.steps} steps, -j {a.jobs}) took {t_ref:.1f} s")

    rng = random.Random(a.seed)
    landed, attempts, seen_counts = 0, 0, {}
    while landed < a.kills:
        attempts += 1
        if attempts > 4 * a.kills:
            print(f"soak: only {landed} kills landed in {attempts} tries: the sweep finished too early "
                  "(raise --steps)")
            return 1
        kind = KINDS[landed % len(KINDS)]
        ok, seen, secs = one_session(a, killed, kind, rng, t_ref, a.kills - landed)
        if not ok:
            print(f"soak: try {attempts} ({kind}): the sweep finished before the kill")
            if su.run_dirs(killed) and progress(killed, a.steps) >= 1:
                # The sweep outran the kills still to come (a moment is drawn from an estimate of the
                # remaining work). What it finished was resumed after every kill so far: check it
                # against the reference now, then start the killed sweep over for the rest.
                if not matches_reference(ref, killed, work):
                    return 1
                print(f"soak: the sweep completed after {landed} kills, identical to the reference; "
                      "starting it over for the remaining kills")
                shutil.rmtree(killed, ignore_errors=True)
            continue
        landed += 1
        seen_counts[seen] = seen_counts.get(seen, 0) + 1
        print(f"soak: kill {landed:2d}/{a.kills} ({kind:10s}) after {secs:5.2f} s, during: {seen:10s}, "
              f"progress {100 * progress(killed, a.steps):5.1f}%")
    t1 = time.time()
    su.run_sweep(a.binary, a.sweep, killed, a.jobs)
    print(f"soak: final resume to completion took {time.time() - t1:.1f} s")

    print(f"soak: {landed} kills landed ({attempts} starts); moments: " +
          ", ".join(f"{k} {v}" for k, v in sorted(seen_counts.items())))
    n = len(su.run_dirs(ref))
    if not matches_reference(ref, killed, work):
        return 1
    print(f"soak: passed: {n} runs, summary.json and metrics.csv identical to the uninterrupted sweep, "
          "no temp or partial files")
    if not a.keep and not a.work:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
