#!/usr/bin/env python3
"""Runs an mdqn sweep on a Ray cluster: one Ray task per planned run (docs/distributed.md).

The sweep is expanded by `mdqn sweep SWEEP.yaml --plan plan.json` (the same plan the local runner
executes); each task runs `mdqn train <config> --run-dir <dir>` with the run's num_cpus/num_gpus, so Ray
places GPU runs one per GPU. Complete runs (summary.json present) are skipped; a run whose worker or
node dies is retried by Ray (max_retries) and `mdqn train` resumes from the run's checkpoint. At the
end `mdqn table` writes the sweep's tables.

    .venv/bin/python scripts/ray_sweep.py experiments/configs/quick.yaml --address HEAD:6379
    .venv/bin/python scripts/ray_sweep.py --plan plan.json            # starts a local Ray instance

Exit status: 0 all runs complete, 1 some run failed, 2 bad input (plan, mdqn path, Ray address).
"""
import argparse
import ctypes
import fcntl
import io
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tarfile
import tempfile
import time

PLAN_FORMAT, PLAN_VERSION = "mdqn-sweep-plan", 1
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class BadInput(Exception):
    """A problem with the command line or the plan: reported as one line, exit status 2."""


def log(msg):
    print(f"[ray_sweep] {msg}", flush=True)


# ----------------------------------------------------------------------------------------- task side
def _die_with_parent():
    # Runs in the forked child before exec: if the Ray worker dies (killed, node lost) its mdqn child
    # must die too, or a retry elsewhere would train the same run directory twice at once.
    libc = ctypes.CDLL("libc.so.6", use_errno=True)
    libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    if os.getppid() == 1:  # the parent died before prctl took effect
        os._exit(1)


def _lock_run(run_dir, wait_s):
    """Exclusive flock on <run>/.ray.lock; the mdqn child inherits it, so a retry waits until an
    earlier attempt's child is really gone (not merely its Ray worker)."""
    fd = os.open(os.path.join(run_dir, ".ray.lock"), os.O_RDWR | os.O_CREAT, 0o644)
    deadline = time.monotonic() + wait_s
    while True:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            return fd
        except BlockingIOError:
            if time.monotonic() > deadline:
                os.close(fd)
                return None
            time.sleep(0.5)


def _write_atomic(path, data):
    tmp = f"{path}.tmp{os.getpid()}"
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _tar_dir(path):
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w:gz") as tar:
        tar.add(path, arcname=os.path.basename(path), filter=lambda t: None if t.name.endswith(".ray.lock") else t)
    return buf.getvalue()


def _untar(data, dest):
    with tarfile.open(fileobj=io.BytesIO(data), mode="r:gz") as tar:
        if hasattr(tarfile, "data_filter"):  # Python >= 3.11.4: refuse links and paths leaving dest
            tar.extractall(dest, filter="data")
        else:
            tar.extractall(dest)


def run_one(run, mdqn, shared, seed_tar, lock_wait_s):
    """One planned run, executed on whichever node Ray picked. Returns a dict, never raises for a
    failed run (a failing `mdqn train` is deterministic: retrying it would fail again)."""
    import ray  # the worker's, already imported there

    t0 = time.time()
    node = ray.get_runtime_context().get_node_id()[:12]
    scratch = None
    if shared:
        run_dir = run["dir"]
    else:  # no shared filesystem: work in node-local scratch, ship the folder back in the result
        scratch = tempfile.mkdtemp(prefix="mdqn-ray-")
        if seed_tar:
            _untar(seed_tar, scratch)
        run_dir = os.path.join(scratch, run["name"])
    result = {"name": run["name"], "node": node, "ok": False, "skipped": False, "rc": None, "attempt": 1}
    try:
        os.makedirs(run_dir, exist_ok=True)
        summary = os.path.join(run_dir, "summary.json")
        if os.path.exists(summary):  # finished by an earlier attempt just before its worker died
            result.update(ok=True, skipped=True)
        else:
            lock = _lock_run(run_dir, lock_wait_s)
            if lock is None:
                result["error"] = f"{run_dir} is locked by another live attempt"
                return result
            config = os.path.join(run_dir, "config.yaml")
            _write_atomic(config, run["config_yaml"].encode())
            attempts = os.path.join(run_dir, "ray_attempts.log")
            with open(attempts, "a") as f:  # who ran it: node, worker pid (the CI test kills one)
                f.write(f"{time.strftime('%Y-%m-%dT%H:%M:%S')} node={node} worker_pid={os.getpid()}\n")
            with open(attempts) as f:
                result["attempt"] = sum(1 for _ in f)
            with open(os.path.join(run_dir, "stdout.log"), "ab") as out:
                proc = subprocess.Popen([mdqn, "train", config, "--run-dir", run_dir, "--quiet"], stdin=subprocess.DEVNULL,
                                        stdout=out, stderr=subprocess.STDOUT, pass_fds=(lock,),
                                        preexec_fn=_die_with_parent)
                result["rc"] = proc.wait()
            os.close(lock)
            result["ok"] = result["rc"] == 0 and os.path.exists(summary)
            if not result["ok"]:
                with open(os.path.join(run_dir, "stdout.log"), "rb") as f:
                    result["error"] = f.read()[-2000:].decode(errors="replace")
        if not shared:
            result["tar"] = _tar_dir(run_dir)
    except OSError as e:
        result["error"] = f"{type(e).__name__}: {e}"
    finally:
        if scratch:
            shutil.rmtree(scratch, ignore_errors=True)
    result["seconds"] = time.time() - t0
    return result


# --------------------------------------------------------------------------------------- driver side
def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__.split("\n\n", 1)[1])
    p.add_argument("sweep", nargs="?", help="sweep YAML (expanded with `mdqn sweep SWEEP --plan`); or give --plan")
    p.add_argument("--plan", help="plan JSON written by `mdqn sweep SWEEP --plan PLAN` (instead of SWEEP)")
    p.add_argument("--set", action="append", default=[], metavar="K=V", help="override for every run (with SWEEP)")
    p.add_argument("--out", help="output folder (with SWEEP; default: the sweep's out_dir). Must be on a "
                                 "filesystem every node sees, unless --no-shared-fs")
    p.add_argument("--mdqn", default=os.path.join(ROOT, "build", "mdqn"),
                   help="mdqn binary; the same path must work on every node (default: %(default)s)")
    p.add_argument("--address", help="Ray cluster address HOST:PORT (or 'auto'); default: start a local Ray instance")
    p.add_argument("--max-retries", type=int, default=3, help="Ray retries of a run whose worker or node died")
    p.add_argument("--no-shared-fs", action="store_true",
                   help="nodes share no filesystem: each task works in node-local scratch and returns the run "
                        "folder to the driver (a node lost mid-run restarts that run from the driver's copy)")
    p.add_argument("--no-table", action="store_true", help="do not run `mdqn table` at the end")
    p.add_argument("--lock-wait", type=float, default=60, help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if (a.sweep is None) == (a.plan is None):
        p.error("give a sweep YAML or --plan PLAN.json (one of them)")
    if a.plan and (a.set or a.out):
        p.error("--set and --out change the plan: give them with SWEEP, or to `mdqn sweep --plan`")
    if a.max_retries < 0:
        p.error("--max-retries: expected an integer >= 0")
    return a


def check_mdqn(path):
    path = os.path.abspath(path)
    if not (os.path.isfile(path) and os.access(path, os.X_OK)):
        raise BadInput(f"--mdqn: {path} is not an executable file (build it: scripts/build.sh)")
    return path


def make_plan(args, mdqn):
    """The plan file: given, or written by `mdqn sweep --plan` (the one expander of sweeps) to a
    temporary file that main() keeps as <sweep_dir>/plan.json."""
    if args.plan:
        return args.plan
    fd, path = tempfile.mkstemp(prefix="mdqn-plan-", suffix=".json")
    os.close(fd)
    cmd = [mdqn, "sweep", args.sweep, "--plan", path] + [x for kv in args.set for x in ("--set", kv)]
    if args.out:
        cmd += ["--out", args.out]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise BadInput(f"`{' '.join(cmd)}` failed:\n{p.stderr.strip() or p.stdout.strip()}")
    return path


def load_plan(path, mdqn):
    # mdqn's own reader validates every field (same checks as `mdqn sweep --from-plan`).
    p = subprocess.run([mdqn, "sweep", "--from-plan", path, "--dry-run"], capture_output=True, text=True)
    if p.returncode != 0:
        raise BadInput(p.stderr.strip() or f"invalid plan {path}")
    with open(path) as f:
        plan = json.load(f)
    if plan.get("format") != PLAN_FORMAT or plan.get("version") != PLAN_VERSION:
        raise BadInput(f"{path}: expected format {PLAN_FORMAT} version {PLAN_VERSION}")
    return plan


def check_address(address):
    """Fails fast (instead of Ray's long connection retries) when HOST:PORT does not answer."""
    if address == "auto":
        return
    hostport = address.split("://", 1)[-1]
    host, sep, port = hostport.rpartition(":")
    if not sep or not port.isdigit():
        raise BadInput(f"--address: expected HOST:PORT, got '{address}'")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=5).close()
    except OSError as e:
        raise BadInput(f"--address: cannot reach a Ray cluster at {address} ({e}); start one with `ray start --head`")


def write_sweep_files(plan):
    os.makedirs(os.path.join(plan["sweep_dir"], "runs"), exist_ok=True)
    _write_atomic(os.path.join(plan["sweep_dir"], "sweep.yaml"), plan["sweep_yaml"].encode())


def seed_of(run):
    """Copy-back mode: the driver's copy of a partly done run (its checkpoint) goes to the node."""
    return _tar_dir(run["dir"]) if os.path.isdir(run["dir"]) else None


def main(argv):
    args = parse_args(argv)
    try:
        mdqn = check_mdqn(args.mdqn)
        plan_path = make_plan(args, mdqn)
        plan = load_plan(plan_path, mdqn)
        if args.address:
            check_address(args.address)
    except BadInput as e:
        print(f"ray_sweep: error: {e}", file=sys.stderr)
        return 2
    import ray

    t0 = time.time()
    write_sweep_files(plan)
    if not args.plan:
        kept = os.path.join(plan["sweep_dir"], "plan.json")
        shutil.move(plan_path, kept)
        plan_path = kept
    runs = plan["runs"]
    todo = [r for r in runs if not os.path.exists(os.path.join(r["dir"], "summary.json"))]
    skipped = len(runs) - len(todo)
    log(f"plan {plan_path}: sweep {plan['sweep']}, {len(runs)} runs, {skipped} already complete, "
        f"{len(todo)} to run -> {plan['sweep_dir']}")
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")  # never phone home
    if args.address:
        ray.init(address=args.address, log_to_driver=False)
    else:
        ray.init(include_dashboard=False, log_to_driver=False)
    res = ray.cluster_resources()
    log(f"Ray {ray.__version__}: {len(ray.nodes())} node(s), {res.get('CPU', 0):g} CPU, {res.get('GPU', 0):g} GPU")
    task = ray.remote(max_retries=args.max_retries, retry_exceptions=False)(run_one)
    pending = {}
    for r in todo:
        ref = task.options(num_cpus=r["resources"]["num_cpus"], num_gpus=r["resources"]["num_gpus"],
                           name=r["name"]).remote(r, mdqn, not args.no_shared_fs,
                                                  seed_of(r) if args.no_shared_fs else None, args.lock_wait)
        pending[ref] = r
    done, failed = skipped, []
    last_note = time.time()

    def on_term(signum, frame):  # `kill` (SIGTERM) cancels as cleanly as Ctrl-C
        raise KeyboardInterrupt
    signal.signal(signal.SIGTERM, on_term)
    try:
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1, timeout=30)
            if not ready:
                if time.time() - last_note > 60:
                    log(f"{done}/{len(runs)} done, {len(failed)} failed, {len(pending)} running or queued")
                    last_note = time.time()
                continue
            r = pending.pop(ready[0])
            try:
                out = ray.get(ready[0])
            except ray.exceptions.RayError as e:  # retries exhausted: worker or node lost every time
                out = {"name": r["name"], "ok": False, "error": f"{type(e).__name__}: {str(e).splitlines()[0]}"}
            if out.get("tar") is not None:
                shutil.rmtree(r["dir"], ignore_errors=True)
                _untar(out["tar"], os.path.dirname(r["dir"]))
            done += 1
            if out["ok"]:
                how = "already complete" if out.get("skipped") else f"{out['seconds']:.1f} s"
                log(f"{done}/{len(runs)} done, {len(failed)} failed: {r['name']} ok on node {out['node']} "
                    f"({how}, attempt {out.get('attempt', 1)})")
            else:
                failed.append(r["name"])
                log(f"{done}/{len(runs)} done, {len(failed)} failed: {r['name']} FAILED: {out.get('error', '')[-600:]}")
    except KeyboardInterrupt:
        log("interrupted: cancelling; rerun the same command to resume from the checkpoints")
        for ref in pending:
            ray.cancel(ref, force=True)
        return 130
    finally:
        ray.shutdown()
    log(f"sweep {plan['sweep']}: {len(runs) - skipped - len(failed)} ran, {skipped} already complete, "
        f"{len(failed)} failed in {time.time() - t0:.1f} s")
    for name in failed:
        print(f"failed: {name}", flush=True)
    if failed:
        return 1
    if not args.no_table:
        p = subprocess.run([mdqn, "table", plan["sweep_dir"]])
        if p.returncode != 0:
            log(f"`mdqn table {plan['sweep_dir']}` failed (status {p.returncode})")
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
