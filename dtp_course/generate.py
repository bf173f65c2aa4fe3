"""Roll out a demonstrator and write the episodes as a real Minari dataset.

``rollout_episodes`` runs a demonstrator in a gymnasium env and returns
Minari ``EpisodeBuffer`` objects; ``write_minari_dataset`` writes them with
``minari.create_dataset_from_buffers`` into a temporary folder and moves the
finished dataset into place, so an interrupted run leaves nothing behind.
"""

import contextlib
import os
import shutil
import tempfile
from pathlib import Path

import gymnasium as gym
import numpy as np
from tqdm.auto import tqdm

__all__ = ["rollout_episodes", "rollout_steps", "episode_buffer", "mean_return", "write_minari_dataset", "minari_path"]


@contextlib.contextmanager
def minari_path(path):
    """Point Minari at ``path`` (its ``MINARI_DATASETS_PATH``) inside the block."""
    old = os.environ.get("MINARI_DATASETS_PATH")
    os.environ["MINARI_DATASETS_PATH"] = str(path)
    try:
        yield Path(path)
    finally:
        if old is None:
            del os.environ["MINARI_DATASETS_PATH"]
        else:
            os.environ["MINARI_DATASETS_PATH"] = old


def rollout_episodes(env_id, policy, n_episodes, seed, progress=True, desc=None):
    """Run ``policy`` for ``n_episodes`` episodes, seeded, and record them.

    Parameters
    ----------
    env_id : str
        A registered gymnasium id, e.g. ``"CartPole-v1"``.
    policy : callable
        ``action = policy(observation)``; if it has ``reset(rng)`` that is
        called at each episode start with the run's generator.
    n_episodes : int
    seed : int
        Episode ``i`` resets the env with ``seed + i``; the policy's noise
        comes from ``numpy.random.default_rng(seed)``.

    Returns
    -------
    list of minari.data_collector.EpisodeBuffer, observations of shape
    (T + 1, obs_dim), actions of shape (T, ...).
    """
    env = gym.make(env_id)
    rng = np.random.default_rng(seed)
    episodes = []
    for index in tqdm(range(n_episodes), desc=desc or f"rollouts {env_id}", disable=not progress):
        episodes.append(_record_episode(env, policy, rng, seed + index, index))
    env.close()
    return episodes


def rollout_steps(env_id, policy, n_steps, seed, progress=True, desc=None):
    """Like :func:`rollout_episodes`, but episodes until ``n_steps`` steps in all.

    The last episode is cut at ``n_steps`` and marked truncated, as D4RL's
    1M-step locomotion datasets are.
    """
    env = gym.make(env_id)
    rng = np.random.default_rng(seed)
    episodes, total = [], 0
    with tqdm(total=n_steps, desc=desc or f"rollouts {env_id}", unit="step", disable=not progress) as bar:
        while total < n_steps:
            episode = _record_episode(env, policy, rng, seed + len(episodes), len(episodes),
                                      max_steps=n_steps - total)
            episodes.append(episode)
            total += len(episode.rewards)
            bar.update(len(episode.rewards))
    env.close()
    return episodes


def _record_episode(env, policy, rng, env_seed, index, max_steps=None):
    from minari.data_collector import EpisodeBuffer

    if hasattr(policy, "reset"):
        policy.reset(rng)
    observation, _ = env.reset(seed=env_seed)
    observations, actions, rewards, terminations, truncations = [observation], [], [], [], []
    done = False
    while not done:
        action = policy(observation)
        observation, reward, terminated, truncated, _ = env.step(action)
        truncated = truncated or (max_steps is not None and len(rewards) + 1 >= max_steps and not terminated)
        observations.append(observation)
        actions.append(action)
        rewards.append(reward)
        terminations.append(terminated)
        truncations.append(truncated)
        done = terminated or truncated
    return EpisodeBuffer(
        id=index,
        seed=env_seed,
        observations=np.asarray(observations),
        actions=np.asarray(actions),
        rewards=np.asarray(rewards, dtype=np.float64),
        terminations=np.asarray(terminations, dtype=bool),
        truncations=np.asarray(truncations, dtype=bool),
        infos={},
    )


def episode_buffer(index, observations, actions, rewards, terminated, seed=None):
    """One ``EpisodeBuffer`` from arrays: (T + 1, obs_dim), (T, act_dim), (T,).

    ``terminated`` says whether the last step ended the episode (else it was truncated).
    """
    from minari.data_collector import EpisodeBuffer

    n = len(rewards)
    terminations = np.zeros(n, dtype=bool)
    truncations = np.zeros(n, dtype=bool)
    (terminations if terminated else truncations)[-1] = True
    return EpisodeBuffer(id=index, seed=seed, observations=np.asarray(observations), actions=np.asarray(actions),
                         rewards=np.asarray(rewards, dtype=np.float64), terminations=terminations,
                         truncations=truncations, infos={})


def mean_return(env_id, policy, n_episodes, seed, progress=False):
    """Average undiscounted return of ``policy`` over ``n_episodes`` seeded episodes."""
    episodes = rollout_episodes(env_id, policy, n_episodes, seed, progress=progress, desc="reference")
    return float(np.mean([np.sum(episode.rewards) for episode in episodes]))


def write_minari_dataset(root, dataset_id, episodes, env_id, ref_min_score, ref_max_score,
                         description, algorithm_name, extra_metadata=None):
    """Write ``episodes`` as Minari dataset ``dataset_id`` under ``root``, atomically.

    The dataset is built in a hidden temporary folder inside ``root`` and
    renamed into place only once Minari has finished writing it.

    Returns
    -------
    pathlib.Path of the dataset folder (``root / dataset_id``).
    """
    import minari

    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    final = root / dataset_id
    staging = Path(tempfile.mkdtemp(prefix=".making-", dir=root))
    try:
        with minari_path(staging):
            dataset = minari.create_dataset_from_buffers(
                dataset_id=dataset_id,
                buffer=episodes,
                env=env_id,
                eval_env=env_id,
                algorithm_name=algorithm_name,
                author="dtp-course",
                author_email="dtp-course@localhost",
                code_permalink="dtp_course/catalog.py",
                ref_min_score=ref_min_score,
                ref_max_score=ref_max_score,
                description=description,
            )
            if extra_metadata:
                dataset.storage.update_metadata(extra_metadata)
        # Namespace folders (with Minari's namespace_metadata.json) first, then the dataset.
        for source in sorted(staging.glob("**/namespace_metadata.json")):
            target = root / source.relative_to(staging)
            if not target.exists():
                target.parent.mkdir(parents=True, exist_ok=True)
                shutil.copy(source, target)
        final.parent.mkdir(parents=True, exist_ok=True)
        os.replace(staging / dataset_id, final)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return final
