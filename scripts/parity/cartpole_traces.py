#!/usr/bin/env python3
"""Record CartPole-v1 traces from the real Gymnasium (1.4) for the C++ parity tests.

Each value is written with Python's repr, which round-trips: observations as the exact value of
the float32 Gymnasium returns, the state (env.unwrapped.state) as float64. The text format, read
by tests/envs/cartpole_test.cpp:

    R <seed> <4 obs> <4 state>          reset only (default options)
    E <seed> <policy> <extra> [key=value ...]
    O <obs> <4 state>                   the episode's reset observation and state
    S <action> <reward> <terminated> <truncated> <4 state> <obs>

An episode runs from reset(seed=seed) until terminated or truncated, then `extra` more steps if it
terminated (Gymnasium keeps integrating and returns reward 0: the steps after termination). Options
use our env option names; the recorder maps them to upstream: max_episode_steps and
sutton_barto_reward to gymnasium.make, reset_low/reset_high to reset(options={"low", "high"}),
masked_velocity=true to the observation's x and theta (indices 0 and 2). Policies: random (one
default_rng(--action-seed) stream across all episodes), balance (push right when
x + 1.6 x' + 18 theta + 3 theta' > 0 on the float32 observation: holds the pole for 500 steps),
left, right.

Bit parity needs numpy's float64 sin and cos to be libm's (what the C++ env calls). The script
disables numpy's AVX-512 dispatch before importing it unless NPY_DISABLE_CPU_FEATURES is set, checks
that np.sin/np.cos then agree with math.sin/math.cos, and writes the result in the header
(--require-exact makes a mismatch an error).

Usage:
  .venv/bin/python scripts/parity/cartpole_traces.py --out tests/envs/data/cartpole_golden.txt --golden
  .venv/bin/python scripts/parity/cartpole_traces.py --out trace.txt --seed-base 12345
"""
import argparse
import os
import sys

os.environ.setdefault("NPY_DISABLE_CPU_FEATURES", "X86_V4 AVX512_ICL AVX512_SPR")

import math  # noqa: E402
import random  # noqa: E402

import numpy as np  # noqa: E402

EDGE_SEEDS = [0, 1, 2**31 - 1, 2**32 - 1, 2**32, 2**53 + 1, 2**63, 2**64 - 1]


def oracle_is_libm_exact():
    rnd = random.Random(11)
    for _ in range(20000):
        v = rnd.uniform(-4, 4)
        if float(np.sin(np.float64(v))) != math.sin(v) or float(np.cos(np.float64(v))) != math.cos(v):
            return False
    return True


def fmt(values):
    return " ".join(repr(float(v)) for v in values)


def balance(obs):
    return int(1.0 * obs[0] + 1.6 * obs[1] + 18.0 * obs[2] + 3.0 * obs[3] > 0.0)


class Recorder:
    def __init__(self, out, action_seed):
        import gymnasium as gym
        gym.logger.min_level = 40  # the "step() after terminated" warning is the point of `extra`
        self.gym = gym
        self.out = out
        self.actions = np.random.default_rng(action_seed)

    def resets(self, seeds):
        env = self.gym.make("CartPole-v1")
        for s in seeds:
            obs, _ = env.reset(seed=s)
            self.out.write("R %d %s %s\n" % (s, fmt(obs), fmt(env.unwrapped.state)))

    def episode(self, seed, policy, extra=0, **options):
        kwargs = {}
        if "max_episode_steps" in options:
            kwargs["max_episode_steps"] = int(options["max_episode_steps"])
        if options.get("sutton_barto_reward") == "true":
            kwargs["sutton_barto_reward"] = True
        reset_options = {}
        if "reset_low" in options:
            reset_options["low"] = float(options["reset_low"])
        if "reset_high" in options:
            reset_options["high"] = float(options["reset_high"])
        masked = options.get("masked_velocity") == "true"
        env = self.gym.make("CartPole-v1", **kwargs)
        full, _ = env.reset(seed=seed, options=reset_options or None)

        def shown(o):
            return [o[0], o[2]] if masked else list(o)

        tags = " ".join("%s=%s" % kv for kv in sorted(options.items()))
        self.out.write("E %d %s %d%s\n" % (seed, policy, extra, (" " + tags) if tags else ""))
        self.out.write("O %s %s\n" % (fmt(shown(full)), fmt(env.unwrapped.state)))
        left = None
        while left is None or left > 0:
            if policy == "random":
                a = int(self.actions.integers(0, 2))
            elif policy == "balance":
                a = balance(full)
            else:
                a = {"left": 0, "right": 1}[policy]
            full, r, term, trunc, _ = env.step(a)
            self.out.write("S %d %r %d %d %s %s\n" % (a, float(r), term, trunc, fmt(env.unwrapped.state),
                                                     fmt(shown(full))))
            if left is not None:
                left -= 1
            elif trunc:
                break
            elif term:
                left = extra
        env.close()


def record(out, seed_base, golden, action_seed):
    rec = Recorder(out, action_seed)
    b = seed_base
    if golden:
        # Small enough to commit; every option and the truncation at 500 appear at least once.
        rec.resets(list(range(0, 100)) + EDGE_SEEDS)
        for s in range(0, 8):
            rec.episode(s, "random", extra=3)
        rec.episode(0, "balance")                                   # truncated at 500
        rec.episode(1, "balance", masked_velocity="true", max_episode_steps="150")
        rec.episode(2, "random", extra=2, masked_velocity="true")
        rec.episode(3, "random", extra=2, sutton_barto_reward="true")
        rec.episode(4, "left", extra=2)
        rec.episode(5, "right", extra=2)
        rec.episode(6, "balance", max_episode_steps="40")
        rec.episode(7, "random", extra=1, reset_low="-0.2", reset_high="0.15")
        return
    rec.resets(list(range(b, b + 1000)) + EDGE_SEEDS)
    for s in range(b, b + 100):
        rec.episode(s, "random", extra=3)
    for s in range(b, b + 10):
        rec.episode(s, "balance")                                   # 500 steps, truncated
        rec.episode(s, "balance", masked_velocity="true")           # the same, masked
        rec.episode(s, "random", extra=3, masked_velocity="true")
        rec.episode(s, "random", extra=3, sutton_barto_reward="true")
        rec.episode(s, "left", extra=3)
        rec.episode(s, "right", extra=3)
        rec.episode(s, "balance", max_episode_steps="57")
        rec.episode(s, "random", extra=3, reset_low="-0.2", reset_high="0.2")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--out", required=True)
    p.add_argument("--seed-base", type=int, default=0, help="first seed of the live set")
    p.add_argument("--action-seed", type=int, default=0, help="seed of the random policy's action stream")
    p.add_argument("--golden", action="store_true", help="the small committed set instead of the live set")
    p.add_argument("--require-exact", action="store_true", help="fail unless numpy's sin/cos equal libm's")
    a = p.parse_args()
    import gymnasium
    exact = oracle_is_libm_exact()
    if a.require_exact and not exact:
        sys.exit("cartpole_traces: numpy's float64 sin/cos differ from libm here (NPY_DISABLE_CPU_FEATURES=%r); "
                 "bit parity cannot be checked" % os.environ.get("NPY_DISABLE_CPU_FEATURES"))
    with open(a.out, "w") as out:
        out.write("# CartPole-v1 traces: gymnasium %s, numpy %s, NPY_DISABLE_CPU_FEATURES=%r, sin/cos libm-exact: %s\n"
                  % (gymnasium.__version__, np.__version__, os.environ.get("NPY_DISABLE_CPU_FEATURES"),
                     "yes" if exact else "NO"))
        out.write("# recorded by scripts/parity/cartpole_traces.py%s\n"
                  % (" --golden" if a.golden else " --seed-base %d --action-seed %d" % (a.seed_base, a.action_seed)))
        record(out, a.seed_base, a.golden, a.action_seed)
    return 0


if __name__ == "__main__":
    sys.exit(main())
