#!/usr/bin/env python3
"""Record highway-fast-v0 traces from the real highway-env (1.12.1) for the C++ parity tests.

Each episode is run from reset(seed=s) under one policy to termination or truncation; the file
holds the actions, observations (float32), rewards, flags and the ego state of every step, in the
text format read by tests/envs/highway_parity_test.cpp:

    C <key>=<value> ...          (optional, first: upstream config overrides, e.g. lanes_count=4)
    E <seed> <policy> <steps>
    O <25 reset observation values>
    S <action> <reward> <terminated> <truncated> <ego x> <ego y> <ego heading> <ego speed> <25 obs>

Policies: random (actions from one default_rng(--action-seed) stream across all episodes), idle,
slower, lane_right, faster, lane_left.

Bit parity needs the oracle's numpy to use libm-equivalent math and a BLAS dot without FMA:
this script sets NPY_DISABLE_CPU_FEATURES and OPENBLAS_CORETYPE before importing
numpy unless they are already set, then checks that the oracle really is libm-exact and says so
in the file header.

Usage:
  .venv/bin/python scripts/parity/highway_traces.py --out tests/envs/data/highway_golden.txt \
      --seeds 0-5 --policies random,idle,slower,lane_right,faster
"""
import argparse
import os
import sys

# Must happen before numpy is imported (numpy 2.x dispatch names; OpenBLAS Haswell kernels use
# no FMA in ddot, the SkylakeX ones do).
os.environ.setdefault("NPY_DISABLE_CPU_FEATURES", "X86_V4 AVX512_ICL AVX512_SPR")
os.environ.setdefault("OPENBLAS_CORETYPE", "Haswell")

import math  # noqa: E402
import random  # noqa: E402

import numpy as np  # noqa: E402

POLICIES = {"lane_left": 0, "idle": 1, "lane_right": 2, "faster": 3, "slower": 4}


def oracle_is_libm_exact():
    """True when numpy's transcendental kernels and 2-vector dot agree with libm / naive sums."""
    rnd = random.Random(7)
    for _ in range(4000):
        x = rnd.uniform(-3, 3)
        u = rnd.uniform(-1, 1)
        for f, g, v in ((np.tan, math.tan, x), (np.arctan, math.atan, x), (np.arcsin, math.asin, u),
                        (np.exp, math.exp, x), (np.cos, math.cos, x), (np.sin, math.sin, x)):
            if float(f(np.float64(v))) != g(v):
                return False
        a = np.array([rnd.uniform(-30, 30), rnd.uniform(-30, 30)])
        b = np.array([rnd.uniform(-1, 1), rnd.uniform(-1, 1)])
        if float(np.dot(a, b)) != a[0] * b[0] + a[1] * b[1]:
            return False
        if float(np.power(np.float64(abs(u)), x + 4.0)) != math.pow(abs(u), x + 4.0):
            return False
    return True


def parse_seeds(text):
    seeds = []
    for part in text.split(","):
        if "-" in part:
            lo, hi = part.split("-")
            seeds.extend(range(int(lo), int(hi) + 1))
        elif part:
            seeds.append(int(part))
    return seeds


def f32(v):
    return np.format_float_positional(np.float32(v), unique=True, trim="-")


def parse_config(items):
    """key=value pairs -> dict with int, float, bool or list-of-float values."""
    config = {}
    for item in items:
        key, _, text = item.partition("=")
        if not key or not text:
            sys.exit("highway_traces: --config expects key=value, got '%s'" % item)
        if text in ("true", "false"):
            value = text == "true"
        elif text.startswith("["):
            value = [float(v) for v in text.strip("[]").split(",")]
        else:
            value = float(text)
            if value.is_integer() and "." not in text:
                value = int(value)
        config[key] = value
    return config


def make_env(config):
    import gymnasium as gym
    import highway_env  # noqa: F401  (registers the envs)

    return gym.make("highway-fast-v0", config=config).unwrapped


def run_episode(env, seed, action_fn, max_steps=1000):
    obs, _ = env.reset(seed=seed)
    lines = ["O " + " ".join(f32(v) for v in obs.reshape(-1))]
    steps = 0
    while steps < max_steps:
        a = action_fn()
        obs, reward, terminated, truncated, _ = env.step(a)
        ego = env.vehicle
        steps += 1
        lines.append("S %d %r %d %d %r %r %r %r %s" % (
            a, float(reward), int(terminated), int(truncated), float(ego.position[0]), float(ego.position[1]),
            float(ego.heading), float(ego.speed), " ".join(f32(v) for v in obs.reshape(-1))))
        if terminated or truncated:
            break
    return steps, lines


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--out", required=True, help="trace file to write")
    p.add_argument("--seeds", default="0-5", help="seeds, e.g. 0-5 or 3,9,12 (per policy)")
    p.add_argument("--policies", default="random,idle,slower,lane_right,faster")
    p.add_argument("--action-seed", type=int, default=12345, help="seed of the random policy's action stream")
    p.add_argument("--require-exact", action="store_true", help="fail if the oracle is not libm-exact")
    p.add_argument("--config", nargs="*", default=[], metavar="KEY=VALUE",
                   help="upstream config overrides, also written to the file for the C++ side")
    args = p.parse_args(argv)

    import highway_env

    exact = oracle_is_libm_exact()
    if not exact:
        msg = "oracle numpy is not libm-exact on this host: expect ~1e-13 deviations"
        if args.require_exact:
            sys.exit("highway_traces: " + msg)
        print("highway_traces: warning: " + msg, file=sys.stderr)
    config = parse_config(args.config)
    env = make_env(config)
    seeds = parse_seeds(args.seeds)
    policies = [s.strip() for s in args.policies.split(",") if s.strip()]
    for name in policies:
        if name != "random" and name not in POLICIES:
            sys.exit("highway_traces: unknown policy '%s' (known: random, %s)" % (name, ", ".join(POLICIES)))
    action_rng = np.random.default_rng(args.action_seed)
    out = ["# highway-fast-v0 traces: highway-env %s, numpy %s, libm-exact oracle: %s" % (
        highway_env.__version__ if hasattr(highway_env, "__version__") else "?", np.__version__,
        "yes" if exact else "no"),
        "# written by scripts/parity/highway_traces.py --seeds %s --policies %s --action-seed %d" % (
        args.seeds, ",".join(policies), args.action_seed)]
    if args.config:
        out.append("C " + " ".join(args.config))
    total = 0
    for name in policies:
        if name == "random":
            action_fn = lambda: int(action_rng.integers(5))  # noqa: E731
        else:
            action_fn = (lambda a: (lambda: a))(POLICIES[name])
        for seed in seeds:
            steps, lines = run_episode(env, seed, action_fn)
            out.append("E %d %s %d" % (seed, name, steps))
            out.extend(lines)
            total += steps
    tmp = args.out + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(out) + "\n")
    os.replace(tmp, args.out)
    print("highway_traces: %d episodes, %d steps -> %s" % (len(seeds) * len(policies), total, args.out))


if __name__ == "__main__":
    main()
