#!/usr/bin/env python3
"""A sweep stopped with SIGTERM, rerun, and a second writer of a run directory (CPU).

Usage: restart_check.py MDQN_BINARY [--steps S] [--work DIR] [--keep]

A 1-run CartPole sweep without checkpoints (so a rerun starts the run over) is run once to the end
(the reference). Then:
  1. the same sweep into a second folder is stopped with SIGTERM to the sweep's pid alone (`kill
     PID`, not the process group) while its run trains: no process of the sweep may be left
     running once the sweep has ended;
  2. that sweep is rerun at once, as a user would, to completion: the run's metrics.csv must start
     with the header, have increasing steps, and equal the reference (wall-clock `sps` masked);
  3. two `mdqn train` of the reference's config.yaml into one new run directory: the second must
     stop within seconds with an error naming the directory, the first must finish and its
     metrics.csv equal the reference.
Exit status 0 on success, 1 on a failed check, 2 on bad usage.

Before the sweep passed SIGTERM on to its children and the trainer locked its run directory,
step 1 found the killed sweep's `mdqn train` still running, and in step 2 that process's rows went
into the rerun's new metrics.csv after its header (docs/reliability.md, "Kill-and-resume").
"""
import argparse
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import sweep_util as su  # noqa: E402

HEADER = b"step,episode,episode_return,smoothed_return,episode_length,td_loss,smoothed_td_loss,epsilon,beta,sps"


def write_sweep(path, steps):
    sets = [f"run.total_steps={steps}", "run.checkpoint_every=0", "run.eval_every=0", "run.eval_episodes=2",
            "run.threads=1", f"agent.eps_decay_steps={steps // 2}", "agent.learning_starts=500",
            "run.summary_from_step=0"]
    with open(path, "w") as f:
        f.write("sweep:\n  name: soak\n")
        f.write(f"  base: {os.path.join(su.ROOT, 'experiments', 'configs', 'cartpole.yaml')}\n")
        f.write("  models: [dqn]\n  clips: [10.0]\n  seeds: [1]\n  variants: [full]\n")
        f.write("  set: [" + ", ".join(f'"{s}"' for s in sets) + "]\n")


def session_processes(sid):
    """Pids of the live processes in session `sid` (zombies excluded)."""
    found = []
    for name in os.listdir("/proc"):
        if not name.isdigit():
            continue
        try:
            with open(f"/proc/{name}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if fields[0] != "Z" and int(fields[3]) == sid:  # state, ppid, pgrp, session
            found.append(int(name))
    return found


def wait_for(cond, seconds):
    end = time.time() + seconds
    while time.time() < end:
        if cond():
            return True
        time.sleep(0.05)
    return cond()


def csv_problems(path, reference):
    """What is wrong with a metrics.csv: no header first, a step not after the previous, not the reference."""
    if not os.path.exists(path):
        return [f"{path}: missing"]
    with open(path, "rb") as f:
        lines = f.read().splitlines()
    bad = []
    if not lines or lines[0] != HEADER:
        bad.append(f"{path}:1: expected the header, got {lines[0][:60] if lines else b'(empty file)'}")
    prev = None
    for i, line in enumerate(lines[1:], start=2):
        try:
            step = int(line.split(b",")[0])
        except ValueError:
            bad.append(f"{path}:{i}: not a row: {line[:60]}")
            break
        if prev is not None and step <= prev:
            bad.append(f"{path}:{i}: step {step} after the previous row's {prev}")
            break
        prev = step
    if not bad and su.masked_csv(path) != su.masked_csv(reference):
        bad.append(f"{path}: differs from the uninterrupted run's {reference}")
    return bad


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("binary")
    ap.add_argument("--steps", type=int, default=6000)
    ap.add_argument("--work", help="working folder (default: a temp folder)")
    ap.add_argument("--keep", action="store_true", help="keep the working folder")
    a = ap.parse_args()
    if not os.access(a.binary, os.X_OK):
        print(f"restart_check: {a.binary} is not an executable", file=sys.stderr)
        return 2
    work = a.work or tempfile.mkdtemp(prefix="mdqn-restart-")
    os.makedirs(work, exist_ok=True)
    sweep = os.path.join(work, "sweep.yaml")
    write_sweep(sweep, a.steps)
    ref, killed = os.path.join(work, "ref"), os.path.join(work, "killed")
    failures, leftover = [], []
    try:
        t0 = time.time()
        su.run_sweep(a.binary, sweep, ref, 1)
        t_ref = time.time() - t0
        (ref_dir,) = su.run_dirs(ref)
        ref_csv = os.path.join(ref_dir, "metrics.csv")
        print(f"restart_check: reference sweep took {t_ref:.1f} s")

        # 1. SIGTERM to the sweep's pid alone, while its run trains.
        p = subprocess.Popen(su.sweep_cmd(a.binary, sweep, killed, 1), stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL, start_new_session=True)
        run_dir = os.path.join(killed, "soak", "runs", os.path.basename(ref_dir))
        if not wait_for(lambda: os.path.exists(os.path.join(run_dir, "metrics.csv")), 60):
            failures.append("the killed sweep's run never started")
        time.sleep(min(2.0, t_ref / 4))
        p.send_signal(signal.SIGTERM)
        try:
            p.wait(timeout=30)
        except subprocess.TimeoutExpired:
            failures.append("the sweep did not end within 30 s of SIGTERM")
            p.kill()
            p.wait()
        leftover = session_processes(p.pid)
        if leftover:
            failures.append(f"{len(leftover)} process(es) of the sweep still running after it ended on SIGTERM: "
                            f"{leftover} (its `mdqn train` children)")
        print(f"restart_check: sweep ended on SIGTERM ({p.returncode}); left running: {leftover or 'none'}")

        # 2. Rerun at once, to the end.
        subprocess.run(su.sweep_cmd(a.binary, sweep, killed, 1), stdout=subprocess.DEVNULL,
                       stderr=subprocess.STDOUT)
        wait_for(lambda: not session_processes(p.pid), 120)  # a left-over writer's last rows, before fix
        failures += csv_problems(os.path.join(run_dir, "metrics.csv"), ref_csv)
        if not os.path.exists(os.path.join(run_dir, "summary.json")):
            failures.append(f"{run_dir}: no summary.json after the rerun")

        # 3. Two trainers of one run directory.
        solo = os.path.join(work, "solo")
        cfg = os.path.join(ref_dir, "config.yaml")
        cmd = [a.binary, "train", cfg, "--run-dir", solo, "--quiet"]
        first = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        wait_for(lambda: os.path.exists(os.path.join(solo, "metrics.csv")), 60)
        try:
            second = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=30)
            said = second.stdout.decode(errors="replace")
            if second.returncode == 0 or solo not in said or "in use by another process" not in said:
                failures.append(f"a second `mdqn train` of {solo} was not refused naming the directory "
                                f"(exit status {second.returncode}): {said.strip()[-300:]}")
            else:
                print(f"restart_check: second writer refused: {said.strip().splitlines()[-1][:200]}")
        except subprocess.TimeoutExpired:
            failures.append(f"a second `mdqn train` of {solo} still ran after 30 s beside the first")
        if first.wait(timeout=300) != 0:
            failures.append(f"the first `mdqn train` of {solo} failed ({first.returncode})")
        failures += csv_problems(os.path.join(solo, "metrics.csv"), ref_csv)
    finally:
        for pid in leftover:  # left running by the sweep under test, not by this script
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        if not a.keep and not a.work:
            shutil.rmtree(work, ignore_errors=True)
    for f in failures:
        print(f"restart_check: FAILED: {f}")
    if failures:
        return 1
    print("restart_check: passed: no process left by a SIGTERM'd sweep, the rerun's metrics.csv equals the "
          "uninterrupted run's, and a second writer of a run directory is refused")
    return 0


if __name__ == "__main__":
    sys.exit(main())
