"""Augmented Random Search (ARS V2-t) for linear MuJoCo demonstrators.

H. Mania, A. Guy, B. Recht, "Simple random search of static linear policies
is competitive for reinforcement learning", NeurIPS 2018
(https://arxiv.org/abs/1803.07055).

The policy is ``a = clip(M @ (s - mean) / std)`` with running observation
statistics. Each iteration perturbs ``M`` along ``n_directions`` random
directions ``delta`` (both signs), keeps the ``top_directions`` best, and
steps ``M += step_size / (top * sigma_R) * sum (R+ - R-) delta``.

Every iteration draws its noise from ``default_rng([seed, iteration])`` and
the run keeps the policy each iteration started from (:class:`ARSRun`), so
any iteration's rollouts can be replayed exactly afterwards
(:func:`replay_rollouts`): that is how the *medium-replay* datasets are made
without storing millions of transitions in the repo.
"""

from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import NamedTuple

import gymnasium as gym
import numpy as np
from tqdm.auto import tqdm


@dataclass
class ARSConfig:
    n_directions: int = 8        # directions sampled per iteration (N)
    top_directions: int = 4      # best directions used in the step (b)
    step_size: float = 0.02      # alpha
    noise: float = 0.03          # nu, std of the parameter perturbation
    total_steps: int = 1_000_000  # env steps budget, all training rollouts counted
    alive_bonus: float = 0.0     # subtracted from each reward while training (ARS does this for Hopper/Walker)
    episode_steps: int = 1000    # horizon of a training rollout
    eval_every: int = 10         # evaluate the unperturbed policy every this many iterations
    eval_episodes: int = 5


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


class Rollout(NamedTuple):
    """One episode: observations (T + 1, obs_dim), actions (T, act_dim), rewards (T,)."""

    observations: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    terminated: bool
    seed: int


def rollout(env, policy, seed, horizon):
    """Run ``policy`` for at most ``horizon`` steps from ``env.reset(seed=seed)`` (:func:`dtp_course.rollout.run_episode`)."""
    from ..rollout import run_episode

    episode = run_episode(policy, env, seed, max_steps=horizon)
    return Rollout(episode.observations, episode.actions, episode.rewards, episode.terminated, seed)


def episode_returns(env, policy, n_episodes, seed, horizon):
    """Returns of ``n_episodes`` rollouts from env seeds ``seed + i``, ndarray of shape (n_episodes,)."""
    return np.array([rollout(env, policy, seed + i, horizon).rewards.sum() for i in range(n_episodes)])


def iteration_noise(seed, iteration, config, shape):
    """The directions ``(N, act_dim, obs_dim)`` and env seeds ``(N, 2)`` of one iteration."""
    rng = np.random.default_rng([seed, iteration])
    deltas = rng.standard_normal((config.n_directions, *shape))
    env_seeds = rng.integers(2**31, size=(config.n_directions, 2))
    return deltas, env_seeds


@dataclass
class ARSRun:
    """Everything a training run produced, small enough to commit.

    Attributes
    ----------
    env_id : str
    seed : int
    config : ARSConfig
    weights : ndarray (iterations, act_dim, obs_dim)
        ``M`` at the *start* of each iteration (what its rollouts perturbed).
    obs_mean, obs_std : ndarray (iterations, obs_dim)
        Normalisation each iteration's rollouts used.
    steps : ndarray (iterations,)
        Training env steps counted at the end of each iteration.
    train_return : ndarray (iterations,)
        Mean true return of the iteration's 2N perturbed rollouts.
    eval_iteration, eval_return : ndarray
        Iterations whose starting policy was evaluated, and its mean return.
    final : LinearPolicy
        The policy after the last update.
    wall_seconds : float
    """

    env_id: str
    seed: int
    config: ARSConfig
    weights: np.ndarray
    obs_mean: np.ndarray
    obs_std: np.ndarray
    steps: np.ndarray
    train_return: np.ndarray
    eval_iteration: np.ndarray
    eval_return: np.ndarray
    final: LinearPolicy = field(repr=False)
    wall_seconds: float = 0.0

    def policy(self, iteration):
        """The policy iteration ``iteration`` (0-based) started from."""
        return LinearPolicy(self.weights[iteration], self.obs_mean[iteration], self.obs_std[iteration],
                            self.final.low, self.final.high)

    def save(self, path):
        np.savez_compressed(
            path, env_id=self.env_id, seed=self.seed, config=np.array(list(asdict(self.config).items()), dtype=object),
            weights=self.weights, obs_mean=self.obs_mean, obs_std=self.obs_std, steps=self.steps,
            train_return=self.train_return, eval_iteration=self.eval_iteration, eval_return=self.eval_return,
            final_weights=self.final.weights, final_mean=self.final.obs_mean, final_std=self.final.obs_std,
            low=self.final.low, high=self.final.high, wall_seconds=self.wall_seconds)
        return Path(path)

    @classmethod
    def load(cls, path):
        data = np.load(path, allow_pickle=True)
        final = LinearPolicy(data["final_weights"], data["final_mean"], data["final_std"], data["low"], data["high"])
        config = ARSConfig(**{key: value for key, value in data["config"]})
        return cls(str(data["env_id"]), int(data["seed"]), config, data["weights"], data["obs_mean"],
                   data["obs_std"], data["steps"], data["train_return"], data["eval_iteration"],
                   data["eval_return"], final, float(data["wall_seconds"]))


def _make_env(env_id):
    # The raw MuJoCo env: the rollout loop applies the horizon itself (no wrapper overhead per step).
    return gym.make(env_id, disable_env_checker=True).unwrapped


def train_ars(env_id, config=ARSConfig(), seed=0, progress=True, on_iteration=None):
    """Train a linear policy with ARS V2-t.

    Parameters
    ----------
    env_id : str
    config : ARSConfig
    seed : int
    on_iteration : callable, optional
        ``on_iteration(iteration, steps, policy, mean_return)`` after each update.

    Returns
    -------
    ARSRun
    """
    import time

    start = time.perf_counter()
    env = _make_env(env_id)
    obs_dim, act_dim = env.observation_space.shape[0], env.action_space.shape[0]
    low, high = env.action_space.low, env.action_space.high
    weights, stats = np.zeros((act_dim, obs_dim)), _RunningStats(obs_dim)
    log = {name: [] for name in ("weights", "obs_mean", "obs_std", "steps", "train_return")}
    eval_iteration, eval_return = [], []
    steps, iteration = 0, 0
    bar = tqdm(total=config.total_steps, desc=f"ARS {env_id}", unit="step", disable=not progress)
    while steps < config.total_steps:
        mean, std = stats.mean.copy(), stats.std
        log["weights"].append(weights.copy())
        log["obs_mean"].append(mean)
        log["obs_std"].append(std)
        if iteration % config.eval_every == 0:
            center = LinearPolicy(weights, mean, std, low, high)
            eval_iteration.append(iteration)
            eval_return.append(episode_returns(env, center, config.eval_episodes, 10**9, config.episode_steps).mean())
        deltas, env_seeds = iteration_noise(seed, iteration, config, (act_dim, obs_dim))
        shaped = np.zeros((config.n_directions, 2))
        returns = []
        for k, delta in enumerate(deltas):
            for side, sign in enumerate((1.0, -1.0)):
                policy = LinearPolicy(weights + sign * config.noise * delta, mean, std, low, high)
                episode = rollout(env, policy, int(env_seeds[k, side]), config.episode_steps)
                shaped[k, side] = episode.rewards.sum() - config.alive_bonus * len(episode.rewards)
                returns.append(episode.rewards.sum())
                stats.push_batch(episode.observations[1:])
                steps += len(episode.rewards)
                bar.update(len(episode.rewards))
        best = np.argsort(shaped.max(axis=1))[::-1][: config.top_directions]
        sigma = shaped[best].std() + 1e-8
        weights = weights + config.step_size / (config.top_directions * sigma) * np.einsum(
            "k,kij->ij", shaped[best, 0] - shaped[best, 1], deltas[best])
        log["steps"].append(steps)
        log["train_return"].append(float(np.mean(returns)))
        iteration += 1
        bar.set_postfix(ret=f"{np.mean(returns):.0f}", eval=f"{eval_return[-1]:.0f}")
        if on_iteration is not None:
            on_iteration(iteration, steps, LinearPolicy(weights, stats.mean, stats.std, low, high),
                         float(np.mean(returns)))
    bar.close()
    env.close()
    final = LinearPolicy(weights, stats.mean.copy(), stats.std.copy(), low, high)
    arrays = {name: np.asarray(values) for name, values in log.items()}
    return ARSRun(env_id, seed, config, eval_iteration=np.asarray(eval_iteration),
                  eval_return=np.asarray(eval_return), final=final,
                  wall_seconds=time.perf_counter() - start, **arrays)


def replay_rollouts(run, iterations, progress=True):
    """Re-run the training rollouts of ``iterations`` exactly as training made them.

    Yields
    ------
    (iteration, Rollout) for the 2N rollouts of each iteration, in training order.
    """
    env = _make_env(run.env_id)
    for iteration in tqdm(list(iterations), desc=f"replay {run.env_id}", unit="iter", disable=not progress):
        center = run.policy(iteration)
        deltas, env_seeds = iteration_noise(run.seed, iteration, run.config, center.weights.shape)
        for k, delta in enumerate(deltas):
            for side, sign in enumerate((1.0, -1.0)):
                policy = LinearPolicy(center.weights + sign * run.config.noise * delta, center.obs_mean,
                                      center.obs_std, center.low, center.high)
                yield iteration, rollout(env, policy, int(env_seeds[k, side]), run.config.episode_steps)
    env.close()
