#!/usr/bin/env python3
"""Runs upstream Gymnasium LunarLander-v3 (gymnasium[box2d]) with the heuristic, uniform-random and
no-op policies over seeds S..S+N-1 and writes one CSV per policy, plus the seed-0 reset observation.

Episode k resets with seed S+k. The random policy draws actions from numpy.random.default_rng(S)
with integers(0, 4) per step, continuing across episodes: `mdqn rollout --policy random` draws the
same action stream from its numpy-compatible generator, so only the physics differs.

Usage: .venv/bin/python scripts/parity/lunar_upstream.py --episodes 1000 --out tests/envs/data
"""
import argparse
import csv
import os
import sys

import numpy as np

POLICIES = ("heuristic", "random", "noop")


def outcome(reward, terminated, truncated, obs):
    if terminated and reward == 100:
        return "landed"
    if terminated and reward == -100:
        return "out" if abs(float(obs[0])) >= 1.0 else "crash"
    if truncated:
        return "truncated"
    return "unknown"


def run_policy(policy, seed0, episodes):
    import gymnasium as gym
    from gymnasium.envs.box2d.lunar_lander import heuristic

    env = gym.make("LunarLander-v3")
    arng = np.random.default_rng(seed0)
    rows = []
    for k in range(episodes):
        seed = seed0 + k
        obs, _ = env.reset(seed=seed)
        ret, length = 0.0, 0
        while True:
            if policy == "heuristic":
                a = heuristic(env, obs)
            elif policy == "random":
                a = int(arng.integers(0, 4))
            else:
                a = 0
            obs, r, term, trunc, _ = env.step(a)
            ret += float(r)
            length += 1
            if term or trunc:
                break
        rows.append((seed, ret, length, outcome(r, term, trunc, obs)))
    env.close()
    return rows


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--episodes", type=int, default=1000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", required=True, help="folder for lunar_upstream_<policy>.csv and lunar_upstream_reset.csv")
    p.add_argument("--policies", default=",".join(POLICIES))
    a = p.parse_args()
    import gymnasium as gym
    import Box2D

    os.makedirs(a.out, exist_ok=True)
    versions = f"gymnasium {gym.__version__}, box2d {Box2D.__version__}, numpy {np.__version__}"
    for policy in a.policies.split(","):
        if policy not in POLICIES:
            sys.exit(f"--policies: expected a subset of {POLICIES}, got '{policy}'")
        rows = run_policy(policy, a.seed, a.episodes)
        path = os.path.join(a.out, f"lunar_upstream_{policy}.csv")
        with open(path, "w", newline="") as f:
            f.write(f"# LunarLander-v3 upstream, policy {policy}, {versions}\n")
            w = csv.writer(f, lineterminator="\n")
            w.writerow(["seed", "return", "length", "outcome"])
            for seed, ret, length, oc in rows:
                w.writerow([seed, repr(ret), length, oc])
        rets = np.array([r[1] for r in rows])
        print(f"{policy}: mean {rets.mean():.2f} std {rets.std(ddof=1):.2f} "
              f"mean length {np.mean([r[2] for r in rows]):.1f} -> {path}")
    env = gym.make("LunarLander-v3")
    with open(os.path.join(a.out, "lunar_upstream_reset.csv"), "w", newline="") as f:
        f.write(f"# LunarLander-v3 upstream reset observations, {versions}\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["seed"] + [f"s{i}" for i in range(8)])
        for seed in range(10):
            obs, _ = env.reset(seed=seed)
            w.writerow([seed] + [repr(float(v)) for v in obs])
    # With wind: the reset observation (wind acts in the reset step) and the generator's next
    # random() after reset, which pins the draw count (16 doubles + one 64-bit word for both indices).
    env = gym.make("LunarLander-v3", enable_wind=True)
    with open(os.path.join(a.out, "lunar_upstream_reset_wind.csv"), "w", newline="") as f:
        f.write(f"# LunarLander-v3(enable_wind=True) upstream reset observations, {versions}\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["seed"] + [f"s{i}" for i in range(8)] + ["next_random"])
        for seed in range(10):
            obs, _ = env.reset(seed=seed)
            w.writerow([seed] + [repr(float(v)) for v in obs] + [repr(env.unwrapped.np_random.random())])


if __name__ == "__main__":
    main()
