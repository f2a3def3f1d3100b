"""ale-py's own Python loops, for comparison with `mdqn_envs_tests "[.atari-bench]"` and
`mdqn bench env --env ALE/Pong-v5`: the bare ALEInterface loop (4 act calls + one getScreenRGB into
a reused buffer per agent step, what our bridge runs), gymnasium.make("ALE/Pong-v5"), and that env
plus the authors' cv2 gray + INTER_AREA 84x84 preprocessing. Median of 5 repeats of 2000 steps,
in steps per CPU second (process_time), as the C++ side.

Run: .venv/bin/python tests/envs/atari_bench_ale_py.py
"""
import statistics
import time

import ale_py
import cv2
import gymnasium as gym
import numpy as np
from ale_py import ALEInterface, LoggerMode, roms

STEPS = 2000


def bare_loop():
    ALEInterface.setLoggerMode(LoggerMode.Error)
    ale = ALEInterface()
    ale.setInt("random_seed", 0)
    ale.setFloat("repeat_action_probability", 0.25)
    ale.setInt("max_num_frames_per_episode", 108000)
    ale.loadROM(roms.get_rom_path("pong"))
    actions = ale.getMinimalActionSet()
    buf = np.empty((210, 160, 3), np.uint8)
    rates = []
    for _ in range(5):
        ale.reset_game()
        t0 = time.process_time()
        for t in range(STEPS):  # reset_game() only: no reload, so resets are cheap here
            a = actions[t % 6]
            for _ in range(4):
                ale.act(a)
            ale.getScreenRGB(buf)
            if ale.game_over():
                ale.reset_game()
        rates.append(STEPS / (time.process_time() - t0))
    return statistics.median(rates)


def gym_loop(preprocess):
    """Steps only; reset(seed) (a ROM reload) is timed apart and its mean returned too."""
    env = gym.make("ALE/Pong-v5")
    rates, resets = [], []
    for rep in range(5):
        r0 = time.process_time()
        env.reset(seed=rep)
        resets.append(time.process_time() - r0)
        stepping, t0 = 0.0, time.process_time()
        for t in range(STEPS):
            obs, _, term, trunc, _ = env.step(t % 6)
            if preprocess:
                cv2.resize(cv2.cvtColor(obs, cv2.COLOR_RGB2GRAY), (84, 84), interpolation=cv2.INTER_AREA)
            if term or trunc:
                stepping += time.process_time() - t0
                r0 = time.process_time()
                env.reset(seed=rep)
                resets.append(time.process_time() - r0)
                t0 = time.process_time()
        stepping += time.process_time() - t0
        rates.append(STEPS / stepping)
    return statistics.median(rates), statistics.mean(resets)


if __name__ == "__main__":
    gym.register_envs(ale_py)
    print(f"ale-py {ale_py.__version__}, gymnasium {gym.__version__}, opencv {cv2.__version__}")
    print(f"bare ALEInterface loop (raw RGB)       : {bare_loop():8.0f} steps/s")
    sps, reset = gym_loop(False)
    print(f"gymnasium ALE/Pong-v5 (raw RGB)        : {sps:8.0f} steps/s")
    print(f"gymnasium reset(seed) (ROM reload)     : {1e3 * reset:8.1f} ms")
    print(f"gymnasium ALE/Pong-v5 + cv2 84x84 gray : {gym_loop(True)[0]:8.0f} steps/s")
