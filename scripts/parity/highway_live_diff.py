#!/usr/bin/env python3
"""Live differential test of our highway-fast-v0 against the real highway-env, on fresh seeds.

Records upstream traces (scripts/parity/highway_traces.py) for --episodes-per-policy new seeds
under each policy, then replays them in C++ through the hidden Catch2 case "[live]" of
mdqn_envs_tests with MDQN_HIGHWAY_TRACE pointing at the file. Exits non-zero on any deviation
above 1e-6 or any flag mismatch; skips (exit 0, message) when highway-env is not installed.

Usage: .venv/bin/python scripts/parity/highway_live_diff.py [--build build] [--episodes-per-policy 40]
"""
import argparse
import os
import secrets
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--build", default=os.path.join(ROOT, "build"), help="build directory holding tests/envs/mdqn_envs_tests")
    p.add_argument("--episodes-per-policy", type=int, default=40)
    p.add_argument("--policies", default="random,idle,slower,lane_right,faster")
    p.add_argument("--seed-base", type=int, default=None, help="first seed (default: fresh random)")
    p.add_argument("--keep", help="also copy the recorded trace here")
    p.add_argument("--config", nargs="*", default=[], metavar="KEY=VALUE", help="upstream config overrides")
    args = p.parse_args()

    try:
        import highway_env  # noqa: F401
    except ImportError:
        print("highway_live_diff: highway-env not installed in this Python; skipped")
        return 0
    binary = os.path.join(args.build, "tests", "envs", "mdqn_envs_tests")
    if not os.path.exists(binary):
        sys.exit("highway_live_diff: test binary not found: %s (build mdqn_envs_tests first)" % binary)
    base = args.seed_base if args.seed_base is not None else secrets.randbelow(2**31)
    last = base + args.episodes_per_policy - 1
    print("highway_live_diff: seeds %d-%d, policies %s" % (base, last, args.policies), flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        trace = os.path.join(tmp, "highway_live.txt")
        rc = subprocess.call([sys.executable, os.path.join(HERE, "highway_traces.py"), "--out", trace,
                              "--seeds", "%d-%d" % (base, last), "--policies", args.policies,
                              "--action-seed", str(base)] + (["--config"] + args.config if args.config else []))
        if rc != 0:
            return rc
        if args.keep:
            with open(trace) as src, open(args.keep, "w") as dst:
                dst.write(src.read())
        env = dict(os.environ, MDQN_HIGHWAY_TRACE=trace)
        return subprocess.call([binary, "[live]"], env=env)


if __name__ == "__main__":
    sys.exit(main())
