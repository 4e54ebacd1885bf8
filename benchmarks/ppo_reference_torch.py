#!/usr/bin/env python3
"""The PPO update of benchmarks/ppo_benchmark.cc in PyTorch (rsl_rl's loss), same shapes.

ppo_benchmark passes the shapes of the config it benchmarks (defaults: Lift-Cube's obs 36,
action 8, the paper's [256, 128, 64] ELU MLPs, 5 epochs x 4 minibatches; activations elu, tanh or
relu): actor and critic MLPs with a linear output layer and a learned state-independent log-std;
epochs x minibatches of gather, clipped surrogate + clipped value loss - entropy, backward,
clip_grad_norm_(1.0), Adam.
Prints samples/s (every sample of every epoch), the same counter the C++ benchmark reports.
"""
import argparse
import time

import torch
from torch import nn

ACTIVATIONS = {"elu": nn.ELU, "tanh": nn.Tanh, "relu": nn.ReLU}


def mlp(inp, hidden, out, activation):
    layers, width = [], inp
    for h in hidden:
        layers += [nn.Linear(width, h), ACTIVATIONS[activation]()]
        width = h
    return nn.Sequential(*layers, nn.Linear(width, out))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--envs", type=int, default=512)
    ap.add_argument("--steps", type=int, default=24)
    ap.add_argument("--dtype", choices=["float32", "float64"], default="float32")
    ap.add_argument("--seconds", type=float, default=3.0)
    ap.add_argument("--obs", type=int, default=36)
    ap.add_argument("--act", type=int, default=8)
    ap.add_argument("--epochs", type=int, default=5)
    ap.add_argument("--minibatches", type=int, default=4)
    ap.add_argument("--entropy", type=float, default=0.006)
    ap.add_argument("--actor", type=int, nargs="+", default=[256, 128, 64])
    ap.add_argument("--critic", type=int, nargs="+", default=[256, 128, 64])
    ap.add_argument("--actor-activation", choices=sorted(ACTIVATIONS), default="elu")
    ap.add_argument("--critic-activation", choices=sorted(ACTIVATIONS), default="elu")
    a = ap.parse_args()
    OBS, ACT, EPOCHS, MINIBATCHES = a.obs, a.act, a.epochs, a.minibatches
    torch.set_num_threads(a.threads)
    torch.manual_seed(0)
    dtype = getattr(torch, a.dtype)
    batch = a.envs * a.steps
    mb = batch // MINIBATCHES
    actor = mlp(OBS, a.actor, ACT, a.actor_activation).to(dtype)
    critic = mlp(OBS, a.critic, 1, a.critic_activation).to(dtype)
    log_std = nn.Parameter(torch.zeros(ACT, dtype=dtype))
    params = list(actor.parameters()) + [log_std] + list(critic.parameters())
    opt = torch.optim.Adam(params, lr=1e-4)
    obs = torch.randn(batch, OBS, dtype=dtype)
    with torch.no_grad():
        mean = actor(obs)
        actions = mean + torch.randn_like(mean)
        values = critic(obs).squeeze(-1)
        old_logp = torch.distributions.Normal(mean, log_std.exp()).log_prob(actions).sum(-1)
    adv = torch.randn(batch, dtype=dtype)
    ret = values + torch.randn(batch, dtype=dtype)
    clip, vcoef, ecoef = 0.2, 1.0, a.entropy

    def update():
        for _ in range(EPOCHS):
            perm = torch.randperm(batch)
            for m in range(MINIBATCHES):
                idx = perm[m * mb:(m + 1) * mb]
                o, act, olp, ad, r, ov = obs[idx], actions[idx], old_logp[idx], adv[idx], ret[idx], values[idx]
                mu = actor(o)
                dist = torch.distributions.Normal(mu, log_std.exp())
                logp = dist.log_prob(act).sum(-1)
                entropy = dist.entropy().sum(-1).mean()
                ratio = torch.exp(logp - olp)
                surr = torch.max(-ad * ratio, -ad * torch.clamp(ratio, 1 - clip, 1 + clip)).mean()
                v = critic(o).squeeze(-1)
                vc = ov + (v - ov).clamp(-clip, clip)
                vloss = torch.max((v - r).pow(2), (vc - r).pow(2)).mean()
                loss = surr + vcoef * vloss - ecoef * entropy
                opt.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(params, 1.0)
                opt.step()

    update()  # warm-up
    n, t0 = 0, time.perf_counter()
    while True:
        update()
        n += 1
        el = time.perf_counter() - t0
        if el >= a.seconds:
            break
    print(f"torch {torch.__version__} {a.dtype} threads={a.threads} batch={batch} "
          f"actor={a.actor} critic={a.critic} epochs={EPOCHS}x{MINIBATCHES}: "
          f"{el / n * 1e3:.1f} ms/update, {batch * EPOCHS * n / el:,.0f} samples/s")


if __name__ == "__main__":
    main()
