"""Augmented Random Search (ARS V2-t) for linear MuJoCo demonstrators.

H. Mania, A. Guy, B. Recht, "Simple random search of static linear policies
is competitive for reinforcement learning", NeurIPS 2018
(https://arxiv.org/abs/1803.07055).

The policy is ``a = clip(M @ (s - mean) / std)`` with running observation
statistics. Each iteration perturbs ``M`` along ``n_directions`` random
directions ``delta`` (both signs), keeps the ``top_directions`` best, and
steps ``M += step_size / (top * sigma_R) * sum (R+ - R-) delta``.
"""

from dataclasses import dataclass
from pathlib import Path

import gymnasium as gym
import numpy as np
from tqdm.auto import tqdm


@dataclass
class ARSConfig:
    n_directions: int = 8        # directions sampled per iteration (N)
    top_directions: int = 4      # best directions used in the step (b)
    step_size: float = 0.02      # alpha
    noise: float = 0.03          # nu, std of the parameter perturbation
    total_steps: int = 1_000_000  # env steps budget, all rollouts counted
    alive_bonus: float = 0.0     # subtracted from each reward while training (ARS does this for Hopper/Walker)
    episode_steps: int = 1000    # horizon of a training rollout


class LinearPolicy:
    """``a = clip(M @ ((s - obs_mean) / obs_std), low, high)``.

    Attributes
    ----------
    weights : ndarray of shape (act_dim, obs_dim)
    obs_mean, obs_std : ndarray of shape (obs_dim,)
    low, high : ndarray of shape (act_dim,)
    """

    def __init__(self, weights, obs_mean, obs_std, low, high):
        self.weights, self.obs_mean, self.obs_std = weights, obs_mean, obs_std
        self.low, self.high = low, high

    def __call__(self, observation):
        action = self.weights @ ((observation - self.obs_mean) / self.obs_std)
        return np.clip(action, self.low, self.high).astype(np.float32)

    def save(self, path):
        np.savez(path, weights=self.weights, obs_mean=self.obs_mean, obs_std=self.obs_std,
                 low=self.low, high=self.high)
        return Path(path)

    @classmethod
    def load(cls, path):
        data = np.load(path)
        return cls(data["weights"], data["obs_mean"], data["obs_std"], data["low"], data["high"])


class _RunningStats:
    """Welford's running mean and variance of observations."""

    def __init__(self, dim):
        self.n, self.mean, self.m2 = 0, np.zeros(dim), np.zeros(dim)

    def push_batch(self, batch):
        """Merge a batch of shape (n, dim) (Chan et al.'s parallel update)."""
        n_b = len(batch)
        if n_b == 0:
            return
        mean_b = batch.mean(axis=0)
        delta = mean_b - self.mean
        total = self.n + n_b
        self.m2 += ((batch - mean_b) ** 2).sum(axis=0) + delta**2 * self.n * n_b / total
        self.mean += delta * n_b / total
        self.n = total

    @property
    def std(self):
        if self.n < 2:
            return np.ones_like(self.mean)
        return np.sqrt(np.maximum(self.m2 / (self.n - 1), 1e-8))


def _rollout(env, policy, seed, config):
    observation, _ = env.reset(seed=seed)
    states, total, shaped = [observation], 0.0, 0.0
    for _ in range(config.episode_steps):
        observation, reward, terminated, truncated, _ = env.step(policy(observation))
        total += reward
        shaped += reward - config.alive_bonus
        states.append(observation)
        if terminated or truncated:
            break
    return shaped, total, np.asarray(states)


def train_ars(env_id, config=ARSConfig(), seed=0, progress=True, on_iteration=None):
    """Train a linear policy with ARS V2-t.

    Parameters
    ----------
    env_id : str
    config : ARSConfig
    seed : int
    on_iteration : callable, optional
        ``on_iteration(iteration, steps, policy, mean_return)`` after each
        update, for checkpoints.

    Returns
    -------
    (LinearPolicy, list of dict) the final policy and per-iteration history
    (``steps``, ``train/return_mean`` of the unperturbed-sign rollouts).
    """
    env = gym.make(env_id, max_episode_steps=config.episode_steps)
    obs_dim, act_dim = env.observation_space.shape[0], env.action_space.shape[0]
    rng = np.random.default_rng(seed)
    weights = np.zeros((act_dim, obs_dim))
    stats = _RunningStats(obs_dim)
    low, high = env.action_space.low, env.action_space.high
    steps, history, iteration = 0, [], 0
    bar = tqdm(total=config.total_steps, desc=f"ARS {env_id}", unit="step", disable=not progress)
    while steps < config.total_steps:
        deltas = rng.standard_normal((config.n_directions, act_dim, obs_dim))
        mean, std = stats.mean.copy(), stats.std
        shaped = np.zeros((config.n_directions, 2))
        returns = []
        for k, delta in enumerate(deltas):
            for sign_index, sign in enumerate((1.0, -1.0)):
                policy = LinearPolicy(weights + sign * config.noise * delta, mean, std, low, high)
                shaped[k, sign_index], total, states = _rollout(env, policy, int(rng.integers(2**31)), config)
                returns.append(total)
                stats.push_batch(states)
                steps += len(states) - 1
                bar.update(len(states) - 1)
        best = np.argsort(shaped.max(axis=1))[::-1][: config.top_directions]
        sigma = shaped[best].std() + 1e-8
        weights = weights + config.step_size / (config.top_directions * sigma) * np.einsum(
            "k,kij->ij", shaped[best, 0] - shaped[best, 1], deltas[best])
        iteration += 1
        policy = LinearPolicy(weights.copy(), stats.mean.copy(), stats.std.copy(), low, high)
        history.append({"iteration": iteration, "steps": steps, "train/return_mean": float(np.mean(returns))})
        bar.set_postfix(ret=f"{np.mean(returns):.0f}")
        if on_iteration is not None:
            on_iteration(iteration, steps, policy, float(np.mean(returns)))
    bar.close()
    env.close()
    return policy, history
