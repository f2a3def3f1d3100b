#!/usr/bin/env python3
"""Steps per second of an upstream Python env under a uniform random policy (one thread).

The reference side of `mdqn bench env`: prints one JSON line
  {"env": ID, "steps": N, "wall_seconds": S, "cpu_seconds": C, "steps_per_s": N/S,
   "steps_per_cpu_s": N/C, "episodes": E, "versions": {...}}
and exits 0; exits 3 with {"env": ID, "error": "..."} when the upstream package is missing, and 2
for an unknown env id. Supported ids: highway-fast-v0 (highway-env), LunarLander-v3 (gymnasium[box2d]),
ALE/Pong-v5 and PongNoFrameskip-v4 (ale-py + cv2 84x84 grayscale, as ours; see make()).
Environments are built with gymnasium.make, i.e. as users get them (default wrappers included).

Usage: .venv/bin/python scripts/bench/upstream_env_sps.py --env highway-fast-v0 [--seconds 10]
"""
import argparse
import json
import sys
import time

SUPPORTED = ("highway-fast-v0", "LunarLander-v3", "ALE/Pong-v5", "PongNoFrameskip-v4")


def make(env_id):
    import gymnasium as gym

    versions = {"gymnasium": gym.__version__}
    if env_id == "highway-fast-v0":
        import highway_env

        versions["highway-env"] = getattr(highway_env, "__version__", "?")
    elif env_id == "LunarLander-v3":
        import Box2D  # noqa: F401  (gymnasium[box2d])

        versions["box2d"] = getattr(Box2D, "__version__", "?")
    elif env_id in ("ALE/Pong-v5", "PongNoFrameskip-v4"):
        import ale_py

        gym.register_envs(ale_py)
        versions["ale-py"] = ale_py.__version__
        import cv2
        import numpy as np

        versions["opencv"] = cv2.__version__
        # Our Pong observation is the authors' 84x84 frame (Gymnasium 0.29's cv2 GrayScaleObservation +
        # ResizeObservation); do the same cv2 work here. Gymnasium 1.x's GrayscaleObservation computes
        # in float64 numpy and would make the upstream side about 3x slower than the emulator alone.
        def preprocess(obs):
            return cv2.resize(cv2.cvtColor(obs, cv2.COLOR_RGB2GRAY), (84, 84), interpolation=cv2.INTER_AREA)

        space = gym.spaces.Box(0, 255, (84, 84), np.uint8)
        return gym.wrappers.TransformObservation(gym.make(env_id), preprocess, space), versions
    return gym.make(env_id), versions


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--env", required=True, help="env id: " + ", ".join(SUPPORTED))
    p.add_argument("--seconds", type=float, default=10.0, help="measuring time (after one warm-up episode step)")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()
    if args.env not in SUPPORTED:
        print(json.dumps({"env": args.env, "error": "unsupported env id (supported: %s)" % ", ".join(SUPPORTED)}))
        return 2
    try:
        env, versions = make(args.env)
    except ImportError as e:
        print(json.dumps({"env": args.env, "error": "upstream package missing: %s" % e}))
        return 3
    import numpy as np

    versions["numpy"] = np.__version__
    rng = np.random.default_rng(args.seed)
    n_actions = int(env.action_space.n)
    seed = args.seed
    env.reset(seed=seed)
    env.step(int(rng.integers(n_actions)))  # warm-up: imports, caches, checker wrappers
    steps = episodes = 0
    t0, c0 = time.perf_counter(), time.thread_time()
    while time.perf_counter() - t0 < args.seconds:
        _, _, terminated, truncated, _ = env.step(int(rng.integers(n_actions)))
        steps += 1
        if terminated or truncated:
            episodes += 1
            seed += 1
            env.reset(seed=seed)
    wall, cpu = time.perf_counter() - t0, time.thread_time() - c0
    print(json.dumps({"env": args.env, "steps": steps, "episodes": episodes, "wall_seconds": wall,
                      "cpu_seconds": cpu, "steps_per_s": steps / wall, "steps_per_cpu_s": steps / max(cpu, 1e-9),
                      "versions": versions}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
