"""Records the golden Pong traces of tests/envs/atari_env_test.cpp from upstream Gymnasium + ale-py.

Each trace row is one agent step of `gymnasium.make(id)` driven by a fixed LCG action sequence:
step, action, reward, terminated, truncated, md5 of the RGB screen, md5 of the 84x84 frame that the
authors' pipeline (Gymnasium 0.29 GrayScaleObservation = cv2 RGB2GRAY, then cv2.resize INTER_AREA)
makes from it. Row 0 is the reset observation. Also writes one golden 84x84 frame as binary PGM.

Run: .venv/bin/python tests/envs/atari_record_golden.py   (ale-py 0.12.1, gymnasium 1.x, opencv-python-headless)
"""
import hashlib
import pathlib

import ale_py
import cv2
import gymnasium as gym
import numpy as np

DATA = pathlib.Path(__file__).resolve().parent / "data"
MASK = (1 << 64) - 1


def lcg_actions(seed, n, num_actions):
    """The action stream the C++ test regenerates: x <- x * 6364136223846793005 + 1442695040888963407."""
    x, out = seed, []
    for _ in range(n):
        x = (x * 6364136223846793005 + 1442695040888963407) & MASK
        out.append((x >> 33) % num_actions)
    return out


def preprocess(rgb):
    gray = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
    return cv2.resize(gray, (84, 84), interpolation=cv2.INTER_AREA)


def md5(a):
    return hashlib.md5(np.ascontiguousarray(a).tobytes()).hexdigest()


def record(env_id, seed, action_seed, max_steps, out_name, pgm_step=None, **kwargs):
    env = gym.make(env_id, **kwargs)
    obs, _ = env.reset(seed=seed)
    actions = lcg_actions(action_seed, max_steps, env.action_space.n)
    rows = [f"0,-1,0,0,0,{md5(obs)},{md5(preprocess(obs))}"]
    for t, a in enumerate(actions, start=1):
        obs, r, term, trunc, _ = env.step(a)
        rows.append(f"{t},{a},{int(r)},{int(term)},{int(trunc)},{md5(obs)},{md5(preprocess(obs))}")
        if pgm_step == t:
            frame = preprocess(obs)
            (DATA / f"atari_pong_v5_seed{seed}_step{t}.pgm").write_bytes(b"P5\n84 84\n255\n" + frame.tobytes())
        if term or trunc:
            break
    header = (f"# {env_id} reset(seed={seed}) kwargs={kwargs}, LCG action seed {action_seed}; "
              f"ale-py {ale_py.__version__}, gymnasium {gym.__version__}, opencv {cv2.__version__}\n"
              "step,action,reward,terminated,truncated,rgb_md5,obs84_md5\n")
    (DATA / out_name).write_text(header + "\n".join(rows) + "\n")
    print(out_name, len(rows) - 1, "steps, return", sum(int(x.split(",")[2]) for x in rows[1:]))


if __name__ == "__main__":
    gym.register_envs(ale_py)
    # A whole episode of ALE/Pong-v5 with sticky actions off, and one with the default p = 0.25.
    record("ALE/Pong-v5", 7, 1, 30000, "atari_pong_v5_nosticky_seed7.csv", pgm_step=200, repeat_action_probability=0.0)
    record("ALE/Pong-v5", 11, 2, 30000, "atari_pong_v5_sticky_seed11.csv")
    # The first 600 frames of PongNoFrameskip-v4.
    record("PongNoFrameskip-v4", 3, 3, 600, "atari_pong_noframeskip_v4_seed3.csv")
