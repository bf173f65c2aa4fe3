"""Run one episode of a policy or a demonstrator: the one roll-out loop of the package.

:func:`run_episode` takes a :class:`~dtp_course.protocols.Policy` (``reset`` /
``act`` / ``observe``, called with a batch of one) or a
:class:`~dtp_course.protocols.Demonstrator` (``start_episode(rng)`` and
``action = demonstrator(observation)``; a plain function is a demonstrator
without randomness) and records what happened. Dataset making
(:func:`rollout_episodes`, :func:`rollout_steps`), reference scores, the
notebooks' paths and frames all go through it; only the scoring of many
episodes side by side (:func:`dtp_course.evaluation.evaluate`) has a loop of
its own, because it steps a vector env.
"""

from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np

from .protocols import Policy

__all__ = ["Episode", "run_episode", "rollout_episodes", "rollout_steps", "mean_return"]


@dataclass
class Episode:
    """What one episode did.

    Attributes
    ----------
    observations : ndarray of shape (T + 1, ...), the reset's observation first
    actions : ndarray of shape (T, ...)
    rewards : ndarray of float64, shape (T,)
    terminations, truncations : ndarray of bool, shape (T,)
    infos : list of T + 1 dicts (the reset's first), kept when ``keep_infos``
    extras : list of whatever ``on_step(env)`` returned after the reset and after each step
    seed : int, the env seed of the reset
    """

    observations: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    terminations: np.ndarray
    truncations: np.ndarray
    seed: int
    infos: list = field(default_factory=list)
    extras: list = field(default_factory=list)

    @property
    def total_reward(self):
        return float(self.rewards.sum())

    @property
    def terminated(self):
        return bool(self.terminations[-1]) if len(self.terminations) else False

    def __len__(self):
        return len(self.rewards)

    def to_buffer(self, index):
        """This episode as a Minari ``EpisodeBuffer`` with id ``index``."""
        from minari.data_collector import EpisodeBuffer

        return EpisodeBuffer(id=index, seed=self.seed, observations=self.observations, actions=self.actions,
                             rewards=self.rewards, terminations=self.terminations, truncations=self.truncations,
                             infos={})


def run_episode(agent, env, seed, *, rng=None, target_return=None, max_steps=None, keep_infos=False,
                on_step: Optional[Callable] = None, until: Optional[Callable] = None,
                perturb: Optional[Callable] = None):
    """Run one seeded episode of ``agent`` in ``env`` (closed by the caller).

    Parameters
    ----------
    agent : Policy or Demonstrator (or a plain ``action = f(observation)`` function)
    env : gymnasium.Env
    seed : int, passed to ``env.reset``
    rng : numpy Generator for a demonstrator's ``start_episode`` (default ``default_rng(seed)``)
    target_return : float, optional, for a return-conditioned policy
    max_steps : int, optional: cut the episode there, marking its last step truncated
    keep_infos : bool, keep the env's info dicts
    on_step : callable, optional: ``on_step(env)`` after the reset and after every step, kept in ``extras``
    until : callable, optional: ``until()`` after every step; True ends the episode there (not marked truncated)
    perturb : callable, optional: ``perturb(action)`` is what the env steps with, while the episode records
        ``action`` itself (DART-style data: perturbed rollouts, clean labels)

    Returns
    -------
    Episode
    """
    is_policy = isinstance(agent, Policy)
    if is_policy:
        agent.reset(None if target_return is None else np.array([target_return], dtype=np.float64))
    elif hasattr(agent, "start_episode"):
        agent.start_episode(np.random.default_rng(seed) if rng is None else rng)
    observation, info = env.reset(seed=seed)
    observations, actions, rewards, terminations, truncations = [observation], [], [], [], []
    infos = [info] if keep_infos else []
    extras = [on_step(env)] if on_step else []
    done = False
    while not done:
        action = agent.act(np.asarray(observation)[None])[0] if is_policy else agent(observation)
        observation, reward, terminated, truncated, info = env.step(action if perturb is None else perturb(action))
        if is_policy:
            agent.observe(np.array([reward], dtype=np.float64))
        truncated = bool(truncated) or (max_steps is not None and len(rewards) + 1 >= max_steps and not terminated)
        observations.append(observation)
        actions.append(action)
        rewards.append(reward)
        terminations.append(bool(terminated))
        truncations.append(truncated)
        if keep_infos:
            infos.append(info)
        if on_step:
            extras.append(on_step(env))
        done = terminated or truncated or (until is not None and until())
    return Episode(observations=np.asarray(observations), actions=np.asarray(actions),
                   rewards=np.asarray(rewards, dtype=np.float64), terminations=np.asarray(terminations, bool),
                   truncations=np.asarray(truncations, bool), seed=seed, infos=infos, extras=extras)


def rollout_episodes(env_id, demonstrator, n_episodes, seed, progress=True, desc=None):
    """``n_episodes`` seeded episodes of ``demonstrator`` as Minari ``EpisodeBuffer`` objects.

    Episode ``i`` resets the env with ``seed + i``; the demonstrator's noise
    comes from one ``numpy.random.default_rng(seed)`` shared by the run.
    """
    import gymnasium as gym
    from tqdm.auto import tqdm

    env = gym.make(env_id)
    rng = np.random.default_rng(seed)
    episodes = [run_episode(demonstrator, env, seed + index, rng=rng).to_buffer(index)
                for index in tqdm(range(n_episodes), desc=desc or f"rollouts {env_id}", disable=not progress)]
    env.close()
    return episodes


def rollout_steps(env_id, demonstrator, n_steps, seed, progress=True, desc=None):
    """Like :func:`rollout_episodes`, but episodes until ``n_steps`` steps in all.

    The last episode is cut at ``n_steps`` and marked truncated, as D4RL's
    1M-step locomotion datasets are.
    """
    import gymnasium as gym
    from tqdm.auto import tqdm

    env = gym.make(env_id)
    rng = np.random.default_rng(seed)
    episodes, total = [], 0
    with tqdm(total=n_steps, desc=desc or f"rollouts {env_id}", unit="step", disable=not progress) as bar:
        while total < n_steps:
            episode = run_episode(demonstrator, env, seed + len(episodes), rng=rng, max_steps=n_steps - total)
            episodes.append(episode.to_buffer(len(episodes)))
            total += len(episode)
            bar.update(len(episode))
    env.close()
    return episodes


def mean_return(env_id, agent, n_episodes, seed):
    """Average undiscounted return of ``agent`` over ``n_episodes`` seeded episodes."""
    episodes = rollout_episodes(env_id, agent, n_episodes, seed, progress=False)
    return float(np.mean([np.sum(episode.rewards) for episode in episodes]))
