"""The two kinds of actors in this course, written down as ``typing.Protocol`` classes.

* A **policy** is what we *learn* and score: RWDTP, RCDTP, the d3rlpy
  baselines, :class:`~dtp_course.guided.CriticGuided`. It runs many episodes
  side by side (``evaluate``), so every call is batched over ``n_envs``.
* A **demonstrator** is what *makes data*: scripted controllers and trained
  networks in :mod:`dtp_course.demonstrators`. It runs one episode at a time
  and draws its noise from the generator it is handed at the episode's start.

The method names differ on purpose, so no object can be mistaken for the
other: :func:`dtp_course.rollout.run_episode` takes either.
"""

from typing import Optional, Protocol, runtime_checkable

import numpy as np

__all__ = ["Policy", "Demonstrator"]


@runtime_checkable
class Policy(Protocol):
    """A fitted policy, batched over ``n_envs`` episodes run side by side.

    Per episode: ``reset(target_return)`` once, then per step ``act`` and ``observe``.
    """

    def reset(self, target_return: Optional[np.ndarray] = None) -> "Policy":
        """Start ``n_envs`` episodes; ``target_return`` of shape (n_envs,) for return-conditioned policies
        (ignored by the others), None for the policy's default. Returns ``self``."""

    def act(self, observations: np.ndarray) -> np.ndarray:
        """Actions for observations of shape (n_envs, obs_dim): (n_envs, act_dim) floats or (n_envs,) labels."""

    def observe(self, rewards: np.ndarray) -> None:
        """Take the rewards of the last step, shape (n_envs,)."""


@runtime_checkable
class Demonstrator(Protocol):
    """A data-making controller: ``action = demonstrator(observation)``, one episode at a time."""

    def start_episode(self, rng: np.random.Generator) -> None:
        """Begin an episode; all of its randomness comes from ``rng`` (same generator, same episode)."""

    def __call__(self, observation: np.ndarray) -> np.ndarray:
        """The action for one observation of shape (obs_dim,)."""
