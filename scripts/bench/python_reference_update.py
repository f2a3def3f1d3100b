#!/usr/bin/env python3
"""Python/PyTorch reference of exactly the DQN update mdqn performs (`mdqn bench train --vs-python`).

Same network shapes and init scheme as mdqn's highway preset (MLP obs -> 256 -> d_model, temporal encoder,
linear Q head), Huber loss weighted by IS weights, grad-norm clipping, AdamW, a target network, and FSSR:
both batches of sequences re-encoded at every update. The Mamba selective scan is a plain sequential loop
over L, as a CPU user without mamba-ssm's CUDA kernels runs it. Run with Debian's python3-torch (the same
LibTorch 1.13 backend as the default mdqn build). Prints one JSON line: {"model", "updates_per_s", ...}.
"""
import argparse
import json
import math
import sys
import time

import torch
import torch.nn as nn
import torch.nn.functional as F


class MambaBlock(nn.Module):
    """Mamba-1 mixer with mamba-ssm's init; selective scan as a sequential loop over time."""

    def __init__(self, d_model, d_state=32, d_conv=4, expand=2, dt_min=1e-3, dt_max=0.1, dt_floor=1e-4):
        super().__init__()
        self.d_inner = expand * d_model
        self.d_state = d_state
        self.dt_rank = math.ceil(d_model / 16)
        self.in_proj = nn.Linear(d_model, 2 * self.d_inner, bias=False)
        self.conv1d = nn.Conv1d(self.d_inner, self.d_inner, d_conv, groups=self.d_inner, padding=d_conv - 1)
        self.x_proj = nn.Linear(self.d_inner, self.dt_rank + 2 * d_state, bias=False)
        self.dt_proj = nn.Linear(self.dt_rank, self.d_inner, bias=True)
        std = self.dt_rank ** -0.5
        nn.init.uniform_(self.dt_proj.weight, -std, std)
        dt = torch.exp(torch.rand(self.d_inner) * (math.log(dt_max) - math.log(dt_min)) + math.log(dt_min))
        dt = dt.clamp(min=dt_floor)
        with torch.no_grad():
            self.dt_proj.bias.copy_(dt + torch.log(-torch.expm1(-dt)))
        A = torch.arange(1, d_state + 1, dtype=torch.float32).repeat(self.d_inner, 1)
        self.A_log = nn.Parameter(torch.log(A))
        self.D = nn.Parameter(torch.ones(self.d_inner))
        self.out_proj = nn.Linear(self.d_inner, d_model, bias=False)

    def forward(self, x):  # (B, L, d_model)
        Bsz, L, _ = x.shape
        xz = self.in_proj(x).transpose(1, 2)
        xs, z = xz.chunk(2, dim=1)
        u = F.silu(self.conv1d(xs)[..., :L])  # (B, Di, L)
        x_dbl = self.x_proj(u.transpose(1, 2))
        dt, Bm, Cm = torch.split(x_dbl, [self.dt_rank, self.d_state, self.d_state], dim=-1)
        delta = F.softplus(self.dt_proj(dt)).transpose(1, 2)  # (B, Di, L)
        A = -torch.exp(self.A_log)
        h = u.new_zeros(Bsz, self.d_inner, self.d_state)
        ys = []
        for t in range(L):
            dA = torch.exp(delta[:, :, t, None] * A)
            dBu = delta[:, :, t, None] * Bm[:, None, t, :] * u[:, :, t, None]
            h = dA * h + dBu
            ys.append((h * Cm[:, None, t, :]).sum(-1))
        y = torch.stack(ys, dim=2) + u * self.D[None, :, None]
        y = y * F.silu(z)
        return self.out_proj(y.transpose(1, 2))


class TransformerEncoder(nn.Module):
    """DTQN-style: learned positional embedding, causal mask, post-LN, output at the last step."""

    def __init__(self, d_model, T, n_layers=2, n_heads=8, ffn_mult=4):
        super().__init__()
        self.pos = nn.Parameter(torch.zeros(1, T, d_model))
        layer = nn.TransformerEncoderLayer(d_model, n_heads, ffn_mult * d_model, dropout=0.0, batch_first=True)
        self.enc = nn.TransformerEncoder(layer, n_layers)
        self.register_buffer("mask", torch.triu(torch.full((T, T), float("-inf")), diagonal=1))

    def forward(self, x):
        return self.enc(x + self.pos[:, : x.shape[1]], mask=self.mask[: x.shape[1], : x.shape[1]])


class QNetwork(nn.Module):
    def __init__(self, kind, obs_dim, n_actions, T, d_model=128, d_state=32):
        super().__init__()
        self.kind = kind
        self.embed = nn.Sequential(nn.Linear(obs_dim, 256), nn.ReLU(), nn.Linear(256, d_model), nn.ReLU())
        if kind == "mamba":
            self.enc = MambaBlock(d_model, d_state)
        elif kind == "lstm":
            self.enc = nn.LSTM(d_model, d_model, batch_first=True)
        elif kind == "transformer":
            self.enc = TransformerEncoder(d_model, T)
        self.head = nn.Linear(d_model, n_actions)

    def forward(self, seq):  # (B, T, obs)
        if self.kind == "dqn":
            return self.head(self.embed(seq[:, -1]))
        e = self.embed(seq)
        h = self.enc(e)[0] if self.kind == "lstm" else self.enc(e)
        return self.head(h[:, -1])


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", required=True, choices=["dqn", "lstm", "transformer", "mamba"])
    p.add_argument("--batch", type=int, default=64)
    p.add_argument("--seq", type=int, default=8)
    p.add_argument("--obs", type=int, default=25)
    p.add_argument("--actions", type=int, default=5)
    p.add_argument("--d-state", type=int, default=32)
    p.add_argument("--updates", type=int, default=200)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--clip", type=float, default=0.5)
    p.add_argument("--serve", action="store_true",
                   help="after warm-up print 'ready', then for each stdin line N run N timed updates and print "
                        "one JSON line; 'quit' or EOF ends (mdqn bench train --vs-python alternates its rounds "
                        "with these)")
    a = p.parse_args()
    torch.set_num_threads(1)
    torch.manual_seed(0)
    online = QNetwork(a.model, a.obs, a.actions, a.seq, d_state=a.d_state)
    target = QNetwork(a.model, a.obs, a.actions, a.seq, d_state=a.d_state)
    target.load_state_dict(online.state_dict())
    opt = torch.optim.AdamW(online.parameters(), lr=5e-4)
    B, T = a.batch, a.seq
    obs = torch.randn(B, T, a.obs)
    nxt = torch.randn(B, T, a.obs)
    act = torch.randint(0, a.actions, (B,))
    rew = torch.rand(B)
    boot = torch.full((B,), 0.8)
    w = torch.rand(B)

    def update():
        q = online(obs).gather(1, act[:, None]).squeeze(1)
        with torch.no_grad():
            y = rew + boot * target(nxt).max(1).values
        loss = (w * F.huber_loss(q, y, reduction="none")).mean()
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(online.parameters(), a.clip)
        opt.step()
        return (q - y).detach().abs()

    for _ in range(10):
        update()
    if a.serve:
        print("ready", flush=True)
        for line in sys.stdin:
            if line.strip() in ("", "quit"):
                break
            n = int(line)
            t0 = time.perf_counter()
            for _ in range(n):
                update()
            print(json.dumps({"model": a.model, "updates_per_s": n / (time.perf_counter() - t0)}), flush=True)
        return
    rates = []
    for _ in range(a.repeats):
        t0 = time.perf_counter()
        for _ in range(a.updates):
            update()
        rates.append(a.updates / (time.perf_counter() - t0))
    rates.sort()
    print(json.dumps({"model": a.model, "updates_per_s": rates[len(rates) // 2], "min": rates[0], "max": rates[-1],
                      "torch": torch.__version__, "threads": torch.get_num_threads()}))


if __name__ == "__main__":
    main()
