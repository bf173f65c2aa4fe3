"""Seconds per SAC update on this machine: our JAX learner (updates jitted into one scan) against a plain torch
SAC update of the same shape, both on one thread, measured in the same run.

    python benchmarks/sac_update.py [--hidden 64 128 256] [--updates 500]

Batch 256, obs 17, act 6 (Walker2d), two critics and an actor with two hidden layers.
"""

import argparse
import os
import time

os.environ.setdefault("XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1")

import numpy as np

from dtp_course.demonstrators.sac import SACConfig, init_state, make_update

OBS, ACT, BATCH = 17, 6, 256


def jax_seconds(hidden, updates, chunk):
    config = SACConfig(hidden=hidden, train_every=chunk)
    state, update = init_state(config, OBS, ACT, 0), make_update(config, ACT)
    rng = np.random.default_rng(0)
    batch = (rng.normal(size=(chunk, BATCH, OBS)).astype(np.float32), rng.uniform(-1, 1, (chunk, BATCH, ACT)).astype(np.float32),
             rng.normal(size=(chunk, BATCH)).astype(np.float32), rng.normal(size=(chunk, BATCH, OBS)).astype(np.float32),
             np.zeros((chunk, BATCH), np.float32))
    state, m = update(state, batch)
    m.block_until_ready()
    start = time.perf_counter()
    for _ in range(updates // chunk):
        state, m = update(state, batch)
    m.block_until_ready()
    return (time.perf_counter() - start) / (updates // chunk * chunk)


def torch_seconds(hidden, updates):
    import torch
    from torch import nn

    torch.set_num_threads(1)

    def mlp(i, o):
        return nn.Sequential(nn.Linear(i, hidden), nn.ReLU(), nn.Linear(hidden, hidden), nn.ReLU(), nn.Linear(hidden, o))

    actor, q1, q2 = mlp(OBS, 2 * ACT), mlp(OBS + ACT, 1), mlp(OBS + ACT, 1)
    t1, t2 = mlp(OBS + ACT, 1), mlp(OBS + ACT, 1)
    opt_a = torch.optim.Adam(actor.parameters(), 3e-4)
    opt_q = torch.optim.Adam(list(q1.parameters()) + list(q2.parameters()), 3e-4)
    log_alpha = torch.zeros(1, requires_grad=True)
    opt_al = torch.optim.Adam([log_alpha], 3e-4)
    obs, nobs = torch.randn(BATCH, OBS), torch.randn(BATCH, OBS)
    act, rew = torch.rand(BATCH, ACT) * 2 - 1, torch.randn(BATCH, 1)

    def sample(o):
        mean, log_std = actor(o).chunk(2, -1)
        log_std = log_std.clamp(-5, 2)
        n = torch.randn_like(mean)
        pre = mean + log_std.exp() * n
        a = torch.tanh(pre)
        lp = (-0.5 * n ** 2 - log_std - 0.919).sum(-1, keepdim=True) - torch.log(1 - a ** 2 + 1e-6).sum(-1, keepdim=True)
        return a, lp

    def step():
        with torch.no_grad():
            na, nlp = sample(nobs)
            x = torch.cat([nobs, na], -1)
            y = rew + 0.99 * (torch.min(t1(x), t2(x)) - log_alpha.exp() * nlp)
        x = torch.cat([obs, act], -1)
        loss = ((q1(x) - y) ** 2).mean() + ((q2(x) - y) ** 2).mean()
        opt_q.zero_grad(); loss.backward(); opt_q.step()
        a, lp = sample(obs)
        x = torch.cat([obs, a], -1)
        loss = (log_alpha.exp().detach() * lp - torch.min(q1(x), q2(x))).mean()
        opt_a.zero_grad(); loss.backward(); opt_a.step()
        loss = -(log_alpha * (lp.detach() - ACT)).mean()
        opt_al.zero_grad(); loss.backward(); opt_al.step()
        with torch.no_grad():
            for t, q in ((t1, q1), (t2, q2)):
                for pt, pq in zip(t.parameters(), q.parameters()):
                    pt.mul_(0.995).add_(0.005 * pq)

    for _ in range(10):
        step()
    start = time.perf_counter()
    for _ in range(updates):
        step()
    return (time.perf_counter() - start) / updates


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hidden", type=int, nargs="+", default=[64, 128, 256])
    parser.add_argument("--updates", type=int, default=500)
    args = parser.parse_args()
    print(f"load average: {os.getloadavg()[0]:.2f}")
    print(f"{'hidden':>6} {'torch ms':>9} {'jax ms (1/call)':>16} {'jax ms (scan 50)':>17}")
    for hidden in args.hidden:
        t = torch_seconds(hidden, args.updates)
        j1 = jax_seconds(hidden, args.updates // 5, 1)
        j50 = jax_seconds(hidden, args.updates, 50)
        print(f"{hidden:>6} {1e3 * t:>9.2f} {1e3 * j1:>16.2f} {1e3 * j50:>17.2f}", flush=True)
