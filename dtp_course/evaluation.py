"""Run a policy for several episodes side by side and score it.

Episodes run in a gymnasium ``SyncVectorEnv``, one env per episode, with one
batched ``policy.act`` per step; each env's first episode is the one counted.
A policy here is anything with ``reset(target_return)``, ``act(observations)``
on a batch and ``observe(rewards)``: RWDTP, RCDTP, and the baselines.
"""

from dataclasses import dataclass
from typing import Optional

import math

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from tqdm.auto import tqdm

from .dataset import OfflineDataset, flatten_observations, normalized_score
from .errors import EnvironmentMismatchError, InvalidInputError

__all__ = ["evaluate", "EvaluationResult", "normalized_score", "check_arguments"]


@dataclass(frozen=True, repr=False)
class EvaluationResult:
    """Per-episode results of :func:`evaluate`.

    Attributes
    ----------
    env_id : str
    returns : ndarray of shape (episodes,), undiscounted episode returns
    normalized_scores : ndarray of shape (episodes,), on the dataset's (or policy's) own references: 0 at its
        random reference return, 100 at its expert one (our scale; ``experiments.paper.d4rl_score`` gives D4RL's)
    lengths : ndarray of shape (episodes,), steps per episode
    """

    env_id: str
    returns: np.ndarray
    normalized_scores: np.ndarray
    lengths: np.ndarray

    @property
    def mean_return(self):
        return float(self.returns.mean())

    @property
    def mean_score(self):
        return float(self.normalized_scores.mean())

    @property
    def return_sem(self):
        """Standard error of :attr:`mean_return`: sample std (ddof 1) / sqrt(episodes); 0 for one episode."""
        return _sem(self.returns)

    @property
    def score_sem(self):
        """Standard error of :attr:`mean_score` over the episodes."""
        return _sem(self.normalized_scores)

    def to_dict(self):
        """Summary with namespaced metric names, for tables and logs."""
        return {
            "eval/return_mean": self.mean_return,
            "eval/return_std": float(self.returns.std()),
            "eval/normalized_score": self.mean_score,
            "eval/normalized_score_std": float(self.normalized_scores.std()),
            "eval/normalized_score_sem": self.score_sem,
            "eval/episode_length_mean": float(self.lengths.mean()),
            "eval/episodes": len(self.returns),
        }

    def __repr__(self):
        return (
            f"EvaluationResult({self.env_id}, {len(self.returns)} episodes, "
            f"return {self.mean_return:.1f} (sd {self.returns.std():.1f}, se {self.return_sem:.1f}), "
            f"score {self.mean_score:.1f} (se {self.score_sem:.1f}))"
        )


def _sem(values):
    values = np.asarray(values, dtype=float)
    return float(values.std(ddof=1) / np.sqrt(len(values))) if len(values) > 1 else 0.0


def _make_vector_env(env, n):
    if isinstance(env, str):
        try:
            return gym.make_vec(env, num_envs=n, vectorization_mode="sync")
        except gym.error.Error as error:  # an unknown or unregistered id
            raise InvalidInputError(f"cannot make env {env!r} ({error}); give a registered gymnasium id, "
                                    "a function that makes an env, or an OfflineDataset") from None
    if callable(env):
        return gym.vector.SyncVectorEnv([env] * n)
    raise InvalidInputError(
        f"evaluate needs an env id, a function that makes an env, or an OfflineDataset (got {type(env).__name__})"
    )


def _finite(value):
    try:
        return math.isfinite(value)
    except OverflowError:  # an int beyond the float range
        return False


def _is_int(value):
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def check_arguments(episodes=10, seed=0, target_return=None, progress=True):
    """Raise :class:`~dtp_course.errors.InvalidInputError` unless :func:`evaluate` can take these arguments.

    ``episodes`` must be a positive integer, ``seed`` an integer >= 0,
    ``target_return`` None or a finite number, ``progress`` True or False
    (bools are not integers here, and numbers are not bools).
    """
    if not (_is_int(episodes) and episodes >= 1):
        raise InvalidInputError(f"episodes must be a positive integer, the number of episodes to run "
                                f"(got {episodes!r})")
    if not (_is_int(seed) and seed >= 0):
        raise InvalidInputError(f"seed must be an integer >= 0; episode i is reset with seed + i (got {seed!r})")
    if target_return is not None and not (
            isinstance(target_return, (int, float, np.integer, np.floating))
            and not isinstance(target_return, (bool, np.bool_)) and _finite(target_return)):
        raise InvalidInputError(f"target_return must be None (the policy's own default) or a finite number "
                                f"(got {target_return!r})")
    if not isinstance(progress, (bool, np.bool_)):
        raise InvalidInputError(f"progress must be True or False (got {progress!r})")


def _check_policy(policy):
    missing = [name for name in ("reset", "act", "observe") if not callable(getattr(policy, name, None))]
    if missing:
        raise InvalidInputError(f"evaluate needs a policy with reset, act and observe (an RWDTP, an RCDTP, a "
                                f"baseline); a {type(policy).__name__} has no {', '.join(missing)}")


def _check_action_space(policy, space, env_id):
    """A fitted tree policy's actions must fit the env's: same kind, same size."""
    own = getattr(policy, "action_space_", None)
    if own is None:
        return
    if isinstance(own, spaces.Discrete):
        same = isinstance(space, spaces.Discrete) and int(own.n) == int(space.n)
    else:
        same = isinstance(own, spaces.Box) and isinstance(space, spaces.Box) and \
            int(np.prod(own.shape)) == int(np.prod(space.shape))
    if not same:
        raise EnvironmentMismatchError(f"this policy's actions live in {own} but {env_id} takes actions in "
                                       f"{space}; evaluate it in the environment it was trained for")


def evaluate(policy, env_or_dataset, episodes=10, seed=0, target_return=None, progress=True):
    """Run ``episodes`` seeded episodes of ``policy`` and score them.

    Parameters
    ----------
    policy : RWDTP, RCDTP or any object with ``reset``, ``act`` and ``observe``
    env_or_dataset : OfflineDataset, str or callable
        A dataset (its env id and reference scores are used), a gymnasium id,
        or a function returning a new env.
    episodes : int >= 1
        Episodes, run side by side; episode ``i`` is reset with ``seed + i``.
    seed : int >= 0
    target_return : float, optional
        Starting target for return-conditioned policies (default: theirs); finite.
    progress : bool
        Show a progress bar of the steps.

    Returns
    -------
    EvaluationResult

    Raises
    ------
    InvalidInputError
        For arguments of the wrong type or value (:func:`check_arguments`).
    EnvironmentMismatchError
        For a policy trained for another environment.
    """
    check_arguments(episodes, seed, target_return, progress)
    _check_policy(policy)
    refs = (getattr(policy, "ref_min_score_", None), getattr(policy, "ref_max_score_", None))
    if isinstance(env_or_dataset, OfflineDataset):
        refs = (env_or_dataset.ref_min_score, env_or_dataset.ref_max_score)
        if env_or_dataset.env_id is None:
            raise InvalidInputError(f"dataset {env_or_dataset.dataset_id!r} names no environment to evaluate in; "
                                    "pass a gymnasium id or a function that makes the env instead")
        env_or_dataset = env_or_dataset.env_id
    envs = _make_vector_env(env_or_dataset, int(episodes))
    try:
        return _run(policy, envs, env_or_dataset, int(episodes), int(seed), target_return, progress, refs)
    finally:
        envs.close()


def _run(policy, envs, env_or_dataset, episodes, seed, target_return, progress, refs):
    # A vector env of callables has no spec; its sub-envs do (gym.make(id, **kwargs) keeps the id).
    spec = envs.spec if envs.spec is not None else envs.envs[0].spec
    env_id = spec.id if spec is not None else str(env_or_dataset)
    if hasattr(policy, "check_env"):
        policy.check_env(env_id)
    _check_action_space(policy, envs.single_action_space, env_id)
    single_obs_space = envs.single_observation_space

    observations, _ = envs.reset(seed=seed)
    if target_return is None:  # a return-conditioned policy's own default target, if it has one
        target_return = getattr(policy, "max_return_", None)
    policy.reset(None if target_return is None else np.full(episodes, target_return, dtype=np.float64))
    returns = np.zeros(episodes)
    lengths = np.zeros(episodes, dtype=np.int64)
    running = np.ones(episodes, dtype=bool)
    with tqdm(desc=f"evaluating on {env_id}", unit="step", leave=False, disable=not progress) as bar:
        while running.any():
            if not isinstance(single_obs_space, spaces.Box):
                observations = flatten_observations(single_obs_space, observations)
            actions = policy.act(observations)
            observations, rewards, terminations, truncations, _ = envs.step(actions)
            policy.observe(rewards)
            returns += np.where(running, rewards, 0.0)
            lengths += running
            running &= ~(terminations | truncations)
            bar.update(1)
    return EvaluationResult(env_id, returns, normalized_score(returns, *refs), lengths)
