"""Helpers shared by soak.py and determinism.py: a small sweep, running it, comparing run folders.

Not a command; import it. The wall-clock fields (the `sps` column of metrics.csv and
`wall_seconds` of summary.json) differ between any two runs by nature and are the only bytes masked
when results are compared; everything else must be byte-identical.
"""
import os
import re
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# Small networks so a 2 x 2 sweep takes tens of seconds on 2 cores; frequent checkpoints give a
# kill many chances to land inside a checkpoint write.
SMALL = ["model.d_model=16", "model.embedding.hidden=[32]", "model.mamba.d_state=8", "agent.sequence_length=4",
         "agent.batch_size=16", "agent.learning_starts=100", "replay.capacity=4000", "run.eval_episodes=2",
         "run.summary_from_step=0"]


def write_sweep(path, steps, checkpoint_every, seeds=(0, 1), models=("mamba", "dqn")):
    sets = SMALL + [f"run.total_steps={steps}", f"run.checkpoint_every={checkpoint_every}",
                    f"run.eval_every={max(steps // 3, 1)}", f"agent.eps_decay_steps={steps * 2 // 3}"]
    with open(path, "w") as f:
        f.write("sweep:\n  name: soak\n")
        f.write(f"  base: {os.path.join(ROOT, 'experiments', 'configs', 'highway.yaml')}\n")
        f.write(f"  models: [{', '.join(models)}]\n  clips: [0.5]\n")
        f.write(f"  seeds: [{', '.join(str(s) for s in seeds)}]\n  variants: [full]\n")
        f.write("  set: [" + ", ".join(f'"{s}"' for s in sets) + "]\n")


def sweep_cmd(binary, sweep_yaml, out, jobs):
    return [binary, "sweep", sweep_yaml, "--out", out, "--jobs", str(jobs)]


def run_sweep(binary, sweep_yaml, out, jobs):
    subprocess.run(sweep_cmd(binary, sweep_yaml, out, jobs), check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.STDOUT)


def run_dirs(out):
    runs = os.path.join(out, "soak", "runs")
    return sorted(os.path.join(runs, d) for d in os.listdir(runs)) if os.path.isdir(runs) else []


def masked_csv(path):
    with open(path, "rb") as f:
        return b"".join(l[: l.rfind(b",")] + b"\n" for l in f.read().splitlines())  # drop `sps`


def masked_json(path):
    with open(path, "rb") as f:
        return re.sub(rb'"wall_seconds": [^}]*', b'"wall_seconds": _', f.read())


def compare_runs(a_out, b_out):
    """Differences between two sweep outputs (summary.json and metrics.csv of every run); [] if none."""
    a = {os.path.basename(d): d for d in run_dirs(a_out)}
    b = {os.path.basename(d): d for d in run_dirs(b_out)}
    diffs = []
    if a.keys() != b.keys():
        diffs.append(f"different runs: {sorted(a.keys() ^ b.keys())}")
    for name in sorted(a.keys() & b.keys()):
        for f, load in (("summary.json", masked_json), ("metrics.csv", masked_csv)):
            pa, pb = os.path.join(a[name], f), os.path.join(b[name], f)
            if not (os.path.exists(pa) and os.path.exists(pb)):
                diffs.append(f"{name}/{f}: missing")
            elif load(pa) != load(pb):
                diffs.append(f"{name}/{f}: differs")
    return diffs


def leftovers(out):
    """Temp or partial files in a finished sweep: *.tmp, checkpoint folders, runs without summary."""
    bad = []
    for top, dirs, files in os.walk(out):
        for d in dirs:
            if d.startswith("checkpoint"):
                bad.append(os.path.join(top, d))
        for f in files:
            if f.endswith(".tmp") or f.endswith(".new") or f.endswith(".old"):
                bad.append(os.path.join(top, f))
    for d in run_dirs(out):
        for f in ("summary.json", "metrics.csv", "model.pt", "config.yaml"):
            if not os.path.exists(os.path.join(d, f)):
                bad.append(os.path.join(d, f) + " (missing)")
    return bad
