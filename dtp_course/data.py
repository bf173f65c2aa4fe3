"""Offline datasets: load Minari datasets into flat arrays, making ours on first use.

``load_dataset(dataset_id)`` looks in the local store (see
:func:`dtp_course.config.datasets_root`). A dataset this project can make
(:data:`dtp_course.catalog.RECIPES`) is generated there on first use; any
other id can be fetched by Minari with ``download=True`` when a network is
available.

Dict observations are flattened with their keys in the order of the
observation space (gymnasium sorts ``Dict`` keys), nested dicts depth first,
each value flattened in C order; ``observation_names`` gives ``key/index``.
"""

import dataclasses
import shutil
from dataclasses import dataclass
from typing import Optional

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from tqdm.auto import tqdm

from . import returns as R
from .catalog import RECIPES, REFERENCE_EPISODES
from .config import datasets_root, pick, quick_mode
from .demonstrators import RandomPolicy
from .errors import (
    CorruptFileError,
    DatasetUnavailableError,
    InvalidInputError,
    UnknownDatasetError,
)
from .generate import mean_return, minari_path, rollout_episodes, write_minari_dataset

__all__ = ["OfflineDataset", "normalized_score", "load_dataset", "make_dataset", "list_datasets", "from_minari",
           "top_episodes"]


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
        n = len(self.rewards)
        if n == 0:
            raise InvalidInputError(f"dataset {self.dataset_id!r} is empty: it has no steps")
        for name in ("observations", "actions", "next_observations", "terminations",
                     "truncations", "episode_starts", "timesteps"):
            if len(getattr(self, name)) != n:
                raise InvalidInputError(
                    f"{name} has {len(getattr(self, name))} rows but rewards has {n}; "
                    "every array needs one row per step"
                )
        for name in ("observations", "actions", "rewards"):
            if not np.isfinite(getattr(self, name)).all():
                raise InvalidInputError(
                    f"{name} of dataset {self.dataset_id!r} contain NaN or inf; "
                    "drop or repair those steps before training"
                )
        if not self.episode_starts[0]:
            raise InvalidInputError("episode_starts[0] must be True")

    @classmethod
    def from_arrays(cls, observations, actions, rewards, episode_starts, action_space, *,
                    terminations=None, env_id=None, dataset_id="custom/arrays-v0",
                    observation_names=None, ref_min_score=None, ref_max_score=None):
        """Build a dataset from flat arrays (no Minari file), e.g. for your own data.

        ``next_observations`` repeats the last observation of each episode,
        ``truncations`` marks the last step of each non-terminated episode.
        """
        observations = np.asarray(observations, dtype=np.float32)
        starts = np.asarray(episode_starts, dtype=bool)
        n = len(starts)
        if n == 0:
            raise InvalidInputError(f"dataset {dataset_id!r} is empty: it has no steps")
        last = np.append(starts[1:], True)
        terminations = np.zeros(n, bool) if terminations is None else np.asarray(terminations, bool)
        next_index = np.where(last, np.arange(n), np.arange(n) + 1)
        dtype = np.int64 if isinstance(action_space, spaces.Discrete) else np.float32
        actions = np.asarray(actions, dtype=dtype)
        if dtype is np.float32:
            actions = actions.reshape(n, -1)
        return cls(
            dataset_id=dataset_id, env_id=env_id, observations=observations, actions=actions,
            rewards=np.asarray(rewards, dtype=np.float64), next_observations=observations[next_index],
            terminations=terminations, truncations=last & ~terminations, episode_starts=starts,
            timesteps=R.episode_timesteps(starts),
            observation_space=spaces.Box(-np.inf, np.inf, observations.shape[1:], np.float32),
            action_space=action_space,
            observation_names=tuple(observation_names or _flat_names(spaces.Box(-1, 1, observations.shape[1:]))),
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
    if not 0.0 < fraction <= 1.0:
        raise InvalidInputError(f"fraction must be in (0, 1] (got {fraction}); 1 keeps every episode")
    returns = dataset.episode_returns()
    n_keep = int(np.ceil(fraction * len(returns) - 1e-9))
    kept = np.sort(np.argsort(-returns, kind="stable")[:n_keep])
    steps = np.isin(R.episode_ids(dataset.episode_starts), kept)
    arrays = {name: getattr(dataset, name)[steps] for name in (
        "observations", "actions", "rewards", "next_observations", "terminations", "truncations",
        "episode_starts", "timesteps")}
    return dataclasses.replace(dataset, dataset_id=f"{dataset.dataset_id}[top {100 * fraction:g}%]", **arrays)


# ----------------------------------------------------------------------------- flattening

def _flatten_batch(space, data):
    """Flatten a batch of observations from ``space`` to shape (n, flat_dim)."""
    if isinstance(space, spaces.Dict):
        return np.concatenate([_flatten_batch(sub, data[key]) for key, sub in space.spaces.items()], axis=1)
    if isinstance(space, spaces.Tuple):
        return np.concatenate([_flatten_batch(sub, part) for sub, part in zip(space.spaces, data)], axis=1)
    if isinstance(space, spaces.Box):
        data = np.asarray(data)
        return data.reshape(len(data), -1).astype(np.float32)
    if isinstance(space, spaces.Discrete):
        return np.asarray(data, dtype=np.float32).reshape(-1, 1)
    raise InvalidInputError(f"observation space {space} cannot be flattened; use Box, Discrete, Dict or Tuple")


def _flat_names(space, prefix="obs"):
    if isinstance(space, spaces.Dict):
        return [n for key, sub in space.spaces.items() for n in _flat_names(sub, key if prefix == "obs" else f"{prefix}/{key}")]
    if isinstance(space, spaces.Tuple):
        return [n for i, sub in enumerate(space.spaces) for n in _flat_names(sub, f"{prefix}/{i}")]
    size = int(np.prod(space.shape)) if space.shape else 1
    return [f"{prefix}/{i}" if size > 1 or prefix == "obs" else prefix for i in range(size)]


def _flat_space(space):
    if isinstance(space, spaces.Box) and len(space.shape) == 1:
        return space
    flat = spaces.flatten_space(space)
    return spaces.Box(flat.low, flat.high, dtype=np.float32)


# ----------------------------------------------------------------------------- Minari -> arrays

def from_minari(minari_dataset, observation_names=None, progress=False):
    """Convert a ``minari.MinariDataset`` into an :class:`OfflineDataset`.

    Parameters
    ----------
    minari_dataset : minari.MinariDataset
    observation_names : sequence of str, optional
        Defaults to the names stored by dtp-course, else ``obs/0``, ``obs/1``, ...
    """
    spec = minari_dataset.spec
    metadata = minari_dataset.storage.metadata
    obs_space, act_space = spec.observation_space, spec.action_space
    parts = {k: [] for k in ("obs", "next_obs", "act", "rew", "term", "trunc", "start")}
    for episode in tqdm(minari_dataset.iterate_episodes(), total=spec.total_episodes,
                        desc="reading episodes", disable=not progress):
        obs = _flatten_batch(obs_space, episode.observations)
        steps = len(episode.rewards)
        parts["obs"].append(obs[:steps])
        parts["next_obs"].append(obs[1:steps + 1])
        parts["act"].append(np.asarray(episode.actions))
        parts["rew"].append(np.asarray(episode.rewards, dtype=np.float64))
        parts["term"].append(np.asarray(episode.terminations, dtype=bool))
        parts["trunc"].append(np.asarray(episode.truncations, dtype=bool))
        start = np.zeros(steps, dtype=bool)
        start[:1] = True
        parts["start"].append(start)
    if not parts["rew"]:
        raise InvalidInputError(f"dataset {spec.dataset_id!r} is empty: it has no episodes")
    arrays = {k: np.concatenate(v) for k, v in parts.items()}
    if isinstance(act_space, spaces.Discrete):
        actions = arrays["act"].astype(np.int64).reshape(-1)
    else:
        actions = arrays["act"].astype(np.float32).reshape(len(arrays["rew"]), -1)
    env_spec = getattr(spec, "eval_env_spec", None) or spec.env_spec
    names = observation_names or metadata.get("dtp_observation_names") or _flat_names(obs_space)
    return OfflineDataset(
        dataset_id=spec.dataset_id,
        env_id=env_spec.id if env_spec is not None else None,
        observations=arrays["obs"],
        actions=actions,
        rewards=arrays["rew"],
        next_observations=arrays["next_obs"],
        terminations=arrays["term"],
        truncations=arrays["trunc"],
        episode_starts=arrays["start"],
        timesteps=R.episode_timesteps(arrays["start"]),
        observation_space=_flat_space(obs_space),
        action_space=act_space,
        observation_names=tuple(names),
        ref_min_score=metadata.get("ref_min_score"),
        ref_max_score=metadata.get("ref_max_score"),
    )


# ----------------------------------------------------------------------------- the store

def _check_id(dataset_id):
    from minari.dataset.minari_dataset import parse_dataset_id

    if not isinstance(dataset_id, str):
        raise InvalidInputError(f"a dataset id is a string like 'dtp/cartpole/medium-v0' (got {dataset_id!r})")
    try:
        parse_dataset_id(dataset_id)
    except ValueError as error:
        raise InvalidInputError(f"{error} Known ids: {', '.join(list_datasets())}") from None


def is_on_disk(dataset_id):
    """True if the local store holds a complete Minari dataset ``dataset_id``."""
    return (datasets_root() / dataset_id / "data" / "metadata.json").exists()


def list_datasets():
    """Ids that ``load_dataset`` can serve here: made by this project, or already on disk.

    Returns
    -------
    list of str, sorted.
    """
    import minari

    with minari_path(datasets_root()):
        try:
            local = set(minari.list_local_datasets())
        except Exception:  # a broken folder must not hide the catalogue
            local = set()
    return sorted(set(RECIPES) | local)


def make_dataset(dataset_id, overwrite=False, progress=True):
    """Generate one of this project's datasets into the local store.

    Sizes follow quick mode (``DTP_QUICK=1``). Writing is atomic: the
    dataset appears only once complete.

    Returns
    -------
    pathlib.Path of the dataset folder.
    """
    if dataset_id not in RECIPES:
        raise UnknownDatasetError(
            f"dtp-course cannot make {dataset_id!r}. It can make: {', '.join(sorted(RECIPES))}"
        )
    recipe = RECIPES[dataset_id]
    root = datasets_root()
    if (root / dataset_id).exists():
        if not overwrite:
            return root / dataset_id
        shutil.rmtree(root / dataset_id)
    action_space = gym.make(recipe.env_id).action_space
    if recipe.build is not None:
        episodes = recipe.build(recipe.seed, progress=progress)
        behaviour_name = dataset_id.split("/")[-1].rsplit("-v", 1)[0]
    else:
        behaviour = recipe.make_behaviour(action_space)
        behaviour_name = type(behaviour).__name__
        episodes = rollout_episodes(recipe.env_id, behaviour, pick(recipe.n_episodes, recipe.quick_episodes),
                                    seed=recipe.seed, progress=progress, desc=f"making {dataset_id}")
    # References use seeds the data episodes never saw.
    ref_seed = recipe.seed + 1_000_000 if recipe.reference_seed is None else recipe.reference_seed
    n_ref = pick(*recipe.reference_episodes)
    if recipe.references is not None:  # fixed by definition (kitchen: 0 and 4 tasks)
        ref_min, ref_max = recipe.references
    else:
        ref_min = _reference(recipe.env_id, RandomPolicy(action_space), "random", n_ref, ref_seed)
        ref_max = _reference(recipe.env_id, recipe.expert, repr(recipe.expert), n_ref, ref_seed)
    return write_minari_dataset(
        root, dataset_id, episodes, recipe.env_id, ref_min, ref_max,
        description=recipe.description,
        algorithm_name=f"{behaviour_name} ({getattr(recipe.expert, '__name__', 'expert')})",
        extra_metadata={
            "dtp_observation_names": list(recipe.observation_names),
            "dtp_seed": recipe.seed,
            "dtp_quick_mode": quick_mode(),
        },
    )


_REFERENCES = {}


def _reference(env_id, policy, name, n_episodes, seed):
    """Mean return of a reference policy, computed once per process (datasets of one robot share it)."""
    key = (env_id, name, n_episodes, seed)
    if key not in _REFERENCES:
        _REFERENCES[key] = mean_return(env_id, policy, n_episodes, seed)
    return _REFERENCES[key]


def load_dataset(dataset_id, download=False, progress=True):
    """Load a Minari dataset as flat arrays, making or downloading it if needed.

    Parameters
    ----------
    dataset_id : str
        ``namespace/name-v0``; see :func:`list_datasets`.
    download : bool
        For ids this project cannot make, let Minari download them.
    progress : bool
        Show a progress bar while generating.

    Returns
    -------
    OfflineDataset
    """
    import minari

    _check_id(dataset_id)
    root = datasets_root()
    if not is_on_disk(dataset_id):
        if dataset_id in RECIPES:
            make_dataset(dataset_id, progress=progress)
        elif download:
            _download(dataset_id, root)
        else:
            raise UnknownDatasetError(
                f"no dataset {dataset_id!r} in {root}, and dtp-course cannot make it. "
                f"Known ids: {', '.join(list_datasets())}. For a Minari remote dataset pass "
                "download=True (needs a network), or copy its folder into that store."
            )
    try:
        with minari_path(root):
            minari_dataset = minari.load_dataset(dataset_id)
            return from_minari(minari_dataset)
    except (InvalidInputError, UnknownDatasetError):
        raise
    except Exception as error:
        raise CorruptFileError(
            f"dataset {dataset_id!r} at {root / dataset_id} cannot be read ({type(error).__name__}: "
            f"{error}). Delete that folder and load it again"
            + (" (it will be regenerated)." if dataset_id in RECIPES else ".")
        ) from error


def _download(dataset_id, root):
    import minari

    with minari_path(root):
        try:
            minari.download_dataset(dataset_id)
        except Exception as error:
            shutil.rmtree(root / dataset_id, ignore_errors=True)  # no half-downloaded folder
            raise DatasetUnavailableError(
                f"could not download {dataset_id!r} with Minari ({type(error).__name__}: {error}). "
                "This machine may be offline: copy the dataset folder into "
                f"{root}, or use one of the datasets dtp-course makes: {', '.join(sorted(RECIPES))}"
            ) from error
