#!/usr/bin/env python3
"""Live parity of our LunarLander-v3 with upstream Gymnasium (needs gymnasium[box2d] in the venv).

1. Records upstream episodes now (lunar_upstream.py: heuristic, random, no-op over seeds
   S..S+N-1, plus the seed 0..9 reset observations) into a temporary folder.
2. Runs the Catch2 parity cases "[lunar][parity]" of mdqn_envs_tests against that folder
   (MDQN_LUNAR_UPSTREAM_DIR): KS test at alpha 0.01, medians, outcome shares, reset obs to 1e-3.
3. With --mdqn, also runs `mdqn rollout` for each policy and prints scipy's two-sample KS p-values
   as an independent cross-check (informational; the Catch2 cases decide pass or fail).

Exit status 0 when the Catch2 cases pass, 1 when they fail, 3 when gymnasium[box2d] is missing.
Usage: .venv/bin/python scripts/parity/lunar_parity.py --tests build/tests/envs/mdqn_envs_tests [--mdqn build/mdqn]
"""
import argparse
import csv
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))


def read_returns(path, column):
    with open(path) as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    idx = rows[0].index(column)
    return [float(r[idx]) for r in rows[1:]]


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--tests", required=True, help="path of the mdqn_envs_tests binary")
    p.add_argument("--mdqn", help="path of the mdqn binary (optional scipy cross-check)")
    p.add_argument("--episodes", type=int, default=1000)
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args()
    try:
        import gymnasium  # noqa: F401
        import Box2D  # noqa: F401
    except ImportError as e:
        print(f"lunar parity: gymnasium[box2d] is not importable by {sys.executable} ({e}); "
              "run scripts/setup-deps.sh", file=sys.stderr)
        return 3
    if a.episodes < 100:
        sys.exit(f"--episodes: expected >= 100 (the Catch2 cases require it), got {a.episodes}")
    with tempfile.TemporaryDirectory(prefix="mdqn-lunar-parity-") as tmp:
        subprocess.run([sys.executable, os.path.join(HERE, "lunar_upstream.py"), "--episodes", str(a.episodes),
                        "--seed", str(a.seed), "--out", tmp], check=True)
        env = dict(os.environ, MDQN_LUNAR_UPSTREAM_DIR=tmp)
        rc = subprocess.run([a.tests, "[lunar][parity]"], env=env).returncode
        if a.mdqn:
            from scipy.stats import ks_2samp
            for policy in ("heuristic", "random", "noop"):
                out = os.path.join(tmp, f"ours_{policy}.csv")
                subprocess.run([a.mdqn, "rollout", "--env", "LunarLander-v3", "--policy", policy, "--episodes",
                                str(a.episodes), "--seed", str(a.seed), "--out", out], check=True,
                               stdout=subprocess.DEVNULL)
                ours = read_returns(out, "return")
                up = read_returns(os.path.join(tmp, f"lunar_upstream_{policy}.csv"), "return")
                res = ks_2samp(ours, up)
                print(f"scipy ks_2samp {policy}: D = {res.statistic:.4f}, p = {res.pvalue:.4f} "
                      f"(ours mean {sum(ours) / len(ours):.2f}, upstream {sum(up) / len(up):.2f})")
    print("lunar parity:", "PASS" if rc == 0 else "FAIL")
    return 0 if rc == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
