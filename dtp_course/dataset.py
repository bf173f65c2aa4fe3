"""The offline dataset as flat arrays: :class:`OfflineDataset`, its checks, and helpers on it.

An :class:`OfflineDataset` holds many episodes laid end to end, one row per
step. It knows nothing about where data come from: :mod:`dtp_course.store`
loads and makes datasets, :mod:`dtp_course.minari_io` converts Minari files.

Every dataset is checked when it is built (lengths, finite values, actions
inside the action space) and its arrays are read-only views, so a dataset that
exists is one that passed those checks.

Dict and Tuple observations are flattened with their keys in the order of the
observation space (gymnasium sorts ``Dict`` keys), nested spaces depth first,
each Box flattened in C order and each Discrete as one integer column;
:func:`flat_space` gives the Box those columns live in.
"""

import dataclasses
import hashlib
import math
from dataclasses import dataclass
from typing import Optional

import numpy as np
from gymnasium import spaces

from . import returns as R
from .errors import InvalidInputError

__all__ = ["OfflineDataset", "normalized_score", "top_episodes", "content_hash", "flatten_observations",
           "flat_space", "flat_names"]

ARRAY_FIELDS = ("observations", "actions", "rewards", "next_observations", "terminations", "truncations",
                "episode_starts", "timesteps")


def normalized_score(returns, ref_min_score, ref_max_score):
    """D4RL normalized score, ``100 * (R - R_random) / (R_expert - R_random)``; NaN without references."""
    returns = np.asarray(returns, dtype=np.float64)
    if ref_min_score is None or ref_max_score is None:
        return np.full_like(returns, np.nan)
    return 100.0 * (returns - ref_min_score) / (ref_max_score - ref_min_score)


@dataclass(frozen=True, repr=False)
class OfflineDataset:
    """Flat arrays of many episodes laid end to end.

    Attributes
    ----------
    dataset_id : str
    env_id : str or None
        Gymnasium id to evaluate in (Minari's ``eval_env_spec`` or ``env_spec``).
    observations : ndarray of float32, shape (n_steps, obs_dim)
    actions : ndarray, shape (n_steps, act_dim) float32, or (n_steps,) int64 if discrete
    rewards : ndarray of float64, shape (n_steps,)
    next_observations : ndarray of float32, shape (n_steps, obs_dim)
    terminations, truncations : ndarray of bool, shape (n_steps,)
    episode_starts : ndarray of bool, shape (n_steps,); True on each episode's first step
    timesteps : ndarray of int64, shape (n_steps,); step index within the episode
    observation_space, action_space : gymnasium.spaces.Space
        ``observation_space`` is the *flattened* Box the arrays live in.
    observation_names : tuple of str, length obs_dim
    ref_min_score, ref_max_score : float or None
        Returns of a random policy and of an expert (D4RL normalisation).

    Every array is a read-only view: edit a copy and build a new dataset
    (``dataclasses.replace``), which checks it again.
    """

    dataset_id: str
    env_id: Optional[str]
    observations: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    next_observations: np.ndarray
    terminations: np.ndarray
    truncations: np.ndarray
    episode_starts: np.ndarray
    timesteps: np.ndarray
    observation_space: spaces.Space
    action_space: spaces.Space
    observation_names: tuple
    ref_min_score: Optional[float] = None
    ref_max_score: Optional[float] = None

    def __post_init__(self):
        _check_arrays(self)
        for name in ARRAY_FIELDS:
            view = np.asarray(getattr(self, name)).view()
            view.setflags(write=False)
            object.__setattr__(self, name, view)

    @classmethod
    def from_arrays(cls, observations, actions, rewards, episode_starts, action_space, *,
                    terminations=None, env_id=None, dataset_id="custom/arrays-v0",
                    observation_names=None, ref_min_score=None, ref_max_score=None):
        """Build a dataset from flat arrays (no Minari file), e.g. for your own data.

        ``next_observations`` repeats the last observation of each episode,
        ``truncations`` marks the last step of each non-terminated episode.
        """
        if not isinstance(action_space, spaces.Space):
            raise InvalidInputError(f"action_space must be a gymnasium space (got {type(action_space).__name__})")
        if not isinstance(dataset_id, str) or not dataset_id:
            raise InvalidInputError(f"dataset_id must be a non-empty string (got {dataset_id!r})")
        if env_id is not None and not isinstance(env_id, str):
            raise InvalidInputError(f"env_id must be a gymnasium id (a string) or None (got {env_id!r})")
        _check_references(ref_min_score, ref_max_score)
        observations = _numeric(observations, "observations", np.float32)
        starts = _flags(episode_starts, "episode_starts")
        n = len(starts)
        if n == 0:
            raise InvalidInputError(f"dataset {dataset_id!r} is empty: it has no steps")
        if observations.ndim == 1 and observations.size == n:
            observations = observations.reshape(n, 1)
        if observations.ndim != 2 or len(observations) != n or observations.shape[1] == 0:
            raise InvalidInputError(f"observations must have shape ({n}, obs_dim) with obs_dim >= 1, one row per "
                                    f"step (got {observations.shape})")
        if observation_names is not None:
            if isinstance(observation_names, str) or not hasattr(observation_names, "__len__") \
                    or len(observation_names) != observations.shape[1] \
                    or not all(isinstance(name, str) for name in observation_names):
                raise InvalidInputError(f"observation_names must hold one string per observation column, "
                                        f"{observations.shape[1]} in all (got {observation_names!r})")
        last = np.append(starts[1:], True)
        terminations = np.zeros(n, bool) if terminations is None else _flags(terminations, "terminations")
        if len(terminations) != n:
            raise InvalidInputError(f"terminations must have shape ({n},), one flag per step "
                                    f"(got {terminations.shape})")
        next_index = np.where(last, np.arange(n), np.arange(n) + 1)
        actions = _numeric(actions, "actions", np.float64)
        if actions.ndim == 0 or len(actions) != n:
            raise InvalidInputError(f"actions must have one row per step, shape ({n}, act_dim) or ({n},) "
                                    f"(got {actions.shape})")
        if not np.isfinite(actions).all():
            raise InvalidInputError(f"actions of dataset {dataset_id!r} contain NaN or inf; "
                                    "drop or repair those steps before training")
        if isinstance(action_space, spaces.Discrete):
            if not np.all(actions == np.round(actions)):
                raise InvalidInputError("actions of a Discrete action space must be whole numbers")
            start, size = int(action_space.start), int(action_space.n)
            outside = (actions < start) | (actions >= start + size)  # checked before the cast to int64 wraps
            if outside.any():
                raise InvalidInputError(f"{int(outside.sum())} actions lie outside Discrete({size}, start={start}), "
                                        f"e.g. {actions[outside][0]:g}; labels must be in [{start}, {start + size})")
            actions = actions.astype(np.int64).reshape(-1)
        else:
            actions = actions.astype(np.float32).reshape(n, -1)
        return cls(
            dataset_id=dataset_id, env_id=env_id, observations=observations, actions=actions,
            rewards=_numeric(rewards, "rewards", np.float64), next_observations=observations[next_index],
            terminations=terminations, truncations=last & ~terminations, episode_starts=starts,
            timesteps=R.episode_timesteps(starts),
            observation_space=spaces.Box(-np.inf, np.inf, observations.shape[1:], np.float32),
            action_space=action_space,
            observation_names=tuple(observation_names if observation_names is not None
                                    else flat_names(spaces.Box(-1, 1, observations.shape[1:]))),
            ref_min_score=ref_min_score, ref_max_score=ref_max_score,
        )

    def __len__(self):
        return len(self.rewards)

    def __repr__(self):
        return (
            f"OfflineDataset({self.dataset_id!r}, {len(self)} steps, {self.n_episodes} episodes, "
            f"obs {self.observations.shape[1:]}, act {self._action_repr()})"
        )

    def _action_repr(self):
        if self.is_discrete:
            return f"{self.action_space.n} discrete"
        return str(self.actions.shape[1:])

    @property
    def is_discrete(self) -> bool:
        """True for a ``Discrete`` action space (classification)."""
        return isinstance(self.action_space, spaces.Discrete)

    @property
    def n_episodes(self) -> int:
        return int(self.episode_starts.sum())

    def episode_returns(self):
        """Undiscounted return of each episode, ndarray of shape (n_episodes,)."""
        return R.episode_returns(self.rewards, self.episode_starts)

    def normalized_score(self, returns):
        """D4RL score of ``returns`` against this dataset's references (NaN without them)."""
        return normalized_score(returns, self.ref_min_score, self.ref_max_score)

    def iter_episodes(self):
        """Yield ``(observations (T + 1, obs_dim), actions (T, ...), rewards (T,), terminated)`` per episode."""
        bounds = np.append(np.flatnonzero(self.episode_starts), len(self))
        for start, stop in zip(bounds[:-1], bounds[1:]):
            observations = np.concatenate([self.observations[start:stop], self.next_observations[stop - 1:stop]])
            yield observations, self.actions[start:stop], self.rewards[start:stop], bool(self.terminations[stop - 1])

    def with_rewards(self, rewards):
        """A copy with other rewards (same shape), e.g. ``returns.delay_rewards(...)``."""
        rewards = np.asarray(rewards, dtype=np.float64)
        if rewards.shape != self.rewards.shape:
            raise InvalidInputError(f"rewards must have shape {self.rewards.shape} (got {rewards.shape})")
        return dataclasses.replace(self, rewards=rewards)

    def select_episodes(self, episodes, suffix=""):
        """A dataset of the episodes with these indices (sorted, repeats allowed: a bootstrap resample).

        Parameters
        ----------
        episodes : array of int, indices into ``range(n_episodes)``
        suffix : str, appended to ``dataset_id`` (e.g. ``"[bootstrap 1]"``)
        """
        episodes = np.asarray(episodes, dtype=np.int64)
        if episodes.size == 0 or episodes.min() < 0 or episodes.max() >= self.n_episodes:
            raise InvalidInputError(f"episode indices must lie in [0, {self.n_episodes}) and not be empty")
        bounds = np.append(np.flatnonzero(self.episode_starts), len(self))
        steps = np.concatenate([np.arange(bounds[e], bounds[e + 1]) for e in episodes])
        arrays = {name: getattr(self, name)[steps] for name in ARRAY_FIELDS}
        return dataclasses.replace(self, dataset_id=f"{self.dataset_id}{suffix}", **arrays)


def _numeric(values, name, dtype):
    try:
        array = np.asarray(values)
        if array.dtype.kind not in "biuf":
            raise TypeError(f"dtype {array.dtype}")
        with np.errstate(over="ignore", invalid="ignore"):  # too large for float32 becomes inf, refused later
            return array.astype(dtype, copy=False)
    except (TypeError, ValueError, OverflowError) as error:
        raise InvalidInputError(f"{name} must be numbers ({error})") from None


def _flags(values, name):
    """A 1-D bool array from bools or 0/1 numbers; raises InvalidInputError for anything else."""
    array = _numeric(values, name, np.float64)
    if array.ndim != 1 or not np.isin(array, (0.0, 1.0)).all():
        raise InvalidInputError(f"{name} must be a 1-D array of True/False, one per step "
                                f"(got shape {array.shape}{'' if array.ndim != 1 else ' with other values'})")
    return array.astype(bool)


def _finite(value):
    try:
        return math.isfinite(value)
    except OverflowError:  # an int beyond the float range
        return False


def _check_references(ref_min_score, ref_max_score):
    for name, value in (("ref_min_score", ref_min_score), ("ref_max_score", ref_max_score)):
        if value is not None and (isinstance(value, (bool, np.bool_))
                                  or not isinstance(value, (int, float, np.integer, np.floating))
                                  or not _finite(value)):
            raise InvalidInputError(f"{name} must be a finite number or None (got {value!r})")
    if (ref_min_score is None) != (ref_max_score is None):
        raise InvalidInputError("give both ref_min_score and ref_max_score (random and expert returns), or neither")
    if ref_min_score is not None and ref_min_score == ref_max_score:
        raise InvalidInputError(f"ref_min_score and ref_max_score are both {ref_min_score}: the normalized score "
                                "would divide by zero; give the random and the expert return")


def _check_arrays(data):
    """Lengths, dtypes, finite values and actions inside the action space; raises InvalidInputError."""
    if not isinstance(data.rewards, np.ndarray) or data.rewards.ndim != 1:
        raise InvalidInputError("rewards must be a 1-D ndarray, one entry per step")
    n = len(data.rewards)
    if n == 0:
        raise InvalidInputError(f"dataset {data.dataset_id!r} is empty: it has no steps")
    for name in ARRAY_FIELDS:
        array = getattr(data, name)
        if not isinstance(array, np.ndarray) or array.ndim == 0:
            raise InvalidInputError(f"{name} must be an ndarray with one row per step (got {type(array).__name__}"
                                    f"{' of shape ()' if isinstance(array, np.ndarray) else ''})")
        if len(array) != n:
            raise InvalidInputError(f"{name} has {len(array)} rows but rewards has {n}; "
                                    "every array needs one row per step")
        if array.dtype.kind not in "biuf":
            raise InvalidInputError(f"{name} must hold numbers (got dtype {array.dtype})")
    for name in ("terminations", "truncations", "episode_starts"):
        if getattr(data, name).dtype != bool or getattr(data, name).ndim != 1:
            raise InvalidInputError(f"{name} must be a 1-D bool array, one flag per step "
                                    f"(got {getattr(data, name).dtype} of shape {getattr(data, name).shape})")
    if data.timesteps.dtype.kind not in "iu" or data.timesteps.ndim != 1:
        raise InvalidInputError(f"timesteps must be a 1-D integer array (got {data.timesteps.dtype} "
                                f"of shape {data.timesteps.shape})")
    for name in ("observations", "next_observations"):
        if getattr(data, name).ndim != 2 or getattr(data, name).shape[1] == 0:
            raise InvalidInputError(f"{name} must have shape (n_steps, obs_dim), obs_dim >= 1 "
                                    f"(got {getattr(data, name).shape})")
    if data.next_observations.shape != data.observations.shape:
        raise InvalidInputError(f"next_observations have shape {data.next_observations.shape} but observations "
                                f"{data.observations.shape}; they must match")
    names = data.observation_names
    if isinstance(names, str) or not hasattr(names, "__len__") or len(names) != data.observations.shape[1]:
        raise InvalidInputError(f"observation_names must hold one name per observation column, "
                                f"{data.observations.shape[1]} in all (got {names!r})")
    for name in ("observations", "next_observations", "actions", "rewards"):
        if not np.isfinite(getattr(data, name)).all():
            raise InvalidInputError(f"{name} of dataset {data.dataset_id!r} contain NaN or inf; "
                                    "drop or repair those steps before training")
    if not data.episode_starts[0]:
        raise InvalidInputError("episode_starts[0] must be True")
    _check_actions(data.actions, data.action_space)


def _check_actions(actions, space):
    if isinstance(space, spaces.Discrete):
        start, n = int(space.start), int(space.n)
        if actions.ndim != 1 or actions.dtype.kind not in "iu":
            raise InvalidInputError(f"actions of a Discrete({n}) space must be integers of shape (n_steps,) "
                                    f"(got {actions.dtype} of shape {actions.shape})")
        outside = (actions < start) | (actions >= start + n)
        if outside.any():
            raise InvalidInputError(f"{int(outside.sum())} actions lie outside Discrete({n}, start={start}), "
                                    f"e.g. {int(actions[outside][0])}; labels must be in [{start}, {start + n})")
    elif isinstance(space, spaces.Box):
        shape = tuple(space.shape)
        if actions.ndim != 2 or actions.shape[1:] != (int(np.prod(shape)),):
            raise InvalidInputError(f"actions must have shape (n_steps, {int(np.prod(shape))}) for {space} "
                                    f"(got {actions.shape})")
        low, high = space.low.reshape(-1), space.high.reshape(-1)
        tolerance = 1e-5 * np.maximum(1.0, np.abs(np.where(np.isfinite(high), high, 0.0)))
        outside = (actions < low - tolerance) | (actions > high + tolerance)
        if outside.any():
            column = int(np.flatnonzero(outside.any(axis=0))[0])
            raise InvalidInputError(f"{int(outside.any(axis=1).sum())} actions lie outside the action space "
                                    f"(e.g. dimension {column}: bounds [{low[column]}, {high[column]}]); "
                                    "clip them or give the right action space")
    else:
        raise InvalidInputError(f"action space {space} is not supported: use Box or Discrete")


def content_hash(dataset, exclude=()):
    """SHA-256 hex digest of a dataset's arrays (every row of every array field, dtypes and shapes included).

    Two datasets with the same hash hold the same steps. Hashing a 1M-step
    locomotion set takes a fraction of a second (``benchmarks/dataset_hash.py``).
    ``exclude`` leaves fields out (the fit cache leaves out rewards where a fit does not read them).
    """
    digest = hashlib.sha256()
    for name in ARRAY_FIELDS:
        if name in exclude:
            continue
        array = np.ascontiguousarray(getattr(dataset, name))
        digest.update(f"{name}:{array.dtype.str}:{array.shape};".encode())
        digest.update(memoryview(array).cast("B"))
    return digest.hexdigest()


def top_episodes(dataset, fraction):
    """The ``fraction`` of episodes with the highest returns (the "%BC" subsets of Chen et al., 2021).

    Parameters
    ----------
    dataset : OfflineDataset
    fraction : float in (0, 1]
        Share of episodes kept: ``ceil(fraction * n_episodes)`` of them, ranked
        by undiscounted return; ties go to the earlier episode.

    Returns
    -------
    OfflineDataset with whole episodes only, in their original order.
    """
    if not (isinstance(fraction, (int, float, np.floating)) and 0.0 < fraction <= 1.0):
        raise InvalidInputError(f"fraction must be in (0, 1] (got {fraction!r}); 1 keeps every episode")
    returns = dataset.episode_returns()
    n_keep = int(np.ceil(fraction * len(returns) - 1e-9))
    kept = np.sort(np.argsort(-returns, kind="stable")[:n_keep])
    return dataset.select_episodes(kept, suffix=f"[top {100 * fraction:g}%]")


# ----------------------------------------------------------------------------- flattening

def flatten_observations(space, data):
    """Flatten a batch of observations from ``space`` to shape (n, flat_dim), float32.

    Box entries are flattened in C order, Discrete ones kept as one integer
    column, Dict keys in the space's order and Tuple entries in order.
    """
    if isinstance(space, spaces.Dict):
        return np.concatenate([flatten_observations(sub, data[key]) for key, sub in space.spaces.items()], axis=1)
    if isinstance(space, spaces.Tuple):
        return np.concatenate([flatten_observations(sub, part) for sub, part in zip(space.spaces, data)], axis=1)
    if isinstance(space, spaces.Box):
        data = np.asarray(data)
        return data.reshape(len(data), -1).astype(np.float32)
    if isinstance(space, spaces.Discrete):
        return np.asarray(data, dtype=np.float32).reshape(-1, 1)
    raise InvalidInputError(f"observation space {space} cannot be flattened; use Box, Discrete, Dict or Tuple")


def _flat_bounds(space):
    if isinstance(space, spaces.Dict):
        parts = [_flat_bounds(sub) for sub in space.spaces.values()]
    elif isinstance(space, spaces.Tuple):
        parts = [_flat_bounds(sub) for sub in space.spaces]
    elif isinstance(space, spaces.Box):
        return space.low.reshape(-1).astype(np.float32), space.high.reshape(-1).astype(np.float32)
    elif isinstance(space, spaces.Discrete):
        return (np.array([space.start], np.float32), np.array([space.start + space.n - 1], np.float32))
    else:
        raise InvalidInputError(f"observation space {space} cannot be flattened; use Box, Discrete, Dict or Tuple")
    return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])


def flat_space(space):
    """The Box that :func:`flatten_observations` of ``space`` lives in (one column per Discrete)."""
    if isinstance(space, spaces.Box) and len(space.shape) == 1:
        return space
    low, high = _flat_bounds(space)
    return spaces.Box(low, high, dtype=np.float32)


def flat_names(space, prefix="obs"):
    """Names of the flattened entries: ``obs/0`` ..., or ``key/index`` for Dict spaces."""
    if isinstance(space, spaces.Dict):
        return [n for key, sub in space.spaces.items()
                for n in flat_names(sub, key if prefix == "obs" else f"{prefix}/{key}")]
    if isinstance(space, spaces.Tuple):
        return [n for i, sub in enumerate(space.spaces) for n in flat_names(sub, f"{prefix}/{i}")]
    size = int(np.prod(space.shape)) if space.shape else 1
    return [f"{prefix}/{i}" if size > 1 or prefix == "obs" else prefix for i in range(size)]
