#!/usr/bin/env python3
"""Checks policies written by `mdqn export` with stock PyTorch only (no mdqn code).

Usage: /usr/bin/python3 scripts/check_export.py POLICY.pt [POLICY.pt ...] [--env ID]

For each file: torch.jit.load with the metadata extra file, the metadata keys and types, the
sidecar POLICY.pt.check.pt (torch.load) reproduced within 1e-5, greedy actions of a batch of
windows, and the clear error for a wrong input shape. Exit codes: 0 ok, 1 a check failed,
3 PyTorch is not installed (Debian: apt install python3-torch).
"""
import argparse
import json
import sys

try:
    import torch
except ImportError:
    print("check_export: PyTorch not found (Debian: apt install python3-torch)", file=sys.stderr)
    sys.exit(3)

META = "mdqn_policy.json"
KEYS = {"format": str, "env_id": str, "env_options": dict, "obs_shape": list, "sequence_length": int,
        "num_actions": int, "action_names": list, "model": dict, "input": dict, "preprocessing": str,
        "mdqn_version": str, "libtorch_version": str}


def check(path, env):
    extra = {META: ""}
    policy = torch.jit.load(path, map_location="cpu", _extra_files=extra)
    policy.eval()
    meta = json.loads(extra[META])
    for key, kind in KEYS.items():
        if not isinstance(meta.get(key), kind):
            raise AssertionError(f"metadata key {key!r} must be {kind.__name__}, got {meta.get(key)!r}")
    if meta["format"] != "mdqn-policy/1":
        raise AssertionError(f"metadata format must be mdqn-policy/1, got {meta['format']!r}")
    if env and meta["env_id"] != env:
        raise AssertionError(f"metadata env_id must be {env!r}, got {meta['env_id']!r}")
    if len(meta["action_names"]) != meta["num_actions"]:
        raise AssertionError(f"{len(meta['action_names'])} action names for {meta['num_actions']} actions")

    side = torch.load(path + ".check.pt")
    obs, q_ref = side["obs_seq"], side["q_values"]
    T, shape = meta["sequence_length"], meta["obs_shape"]
    if list(obs.shape[1:]) != [T] + shape:
        raise AssertionError(f"sidecar obs_seq has shape {list(obs.shape)}, expected [B, {T}, {shape}]")
    with torch.no_grad():
        q = policy(obs)
    if q.shape != q_ref.shape or q.shape[1] != meta["num_actions"]:
        raise AssertionError(f"Q-values have shape {list(q.shape)}, sidecar {list(q_ref.shape)}")
    diff = (q - q_ref).abs().max().item()
    if not diff <= 1e-5:
        raise AssertionError(f"Q-values differ from the sidecar's native values by {diff}")

    try:
        policy(torch.zeros([1, T] + shape[:-1] + [shape[-1] + 1]))
    except Exception as e:  # TorchScript raises torch.jit.Error (a RuntimeError)
        if "must have shape (B, T, " not in str(e):
            raise AssertionError(f"wrong-shape error does not name the expected shape: {e}")
    else:
        raise AssertionError("a wrong input shape was accepted")
    actions = q.argmax(1).tolist()
    print(f"check_export: {path}: {meta['model']['encoder']}/{meta['model']['embedding']} on {meta['env_id']}, "
          f"T={T}, obs {shape}, {meta['num_actions']} actions; sidecar max abs diff {diff:.2e}; "
          f"greedy actions {actions}; torch {torch.__version__} (exported with LibTorch {meta['libtorch_version']})")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("policies", nargs="+")
    ap.add_argument("--env", default="", help="expected env id")
    args = ap.parse_args()
    failed = 0
    for p in args.policies:
        try:
            check(p, args.env)
        except Exception as e:  # report every file, then fail
            print(f"check_export: {p}: FAILED: {e}", file=sys.stderr)
            failed += 1
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
