"""Minari files in and out: read a ``MinariDataset`` into an :class:`OfflineDataset`, write episodes as one.

``from_minari`` flattens any Minari dataset (ours or a genuine one) into flat
arrays. ``write_minari_dataset`` writes episodes with
``minari.create_dataset_from_buffers`` into a hidden folder beside the target,
reads them back, stores their content hash in the metadata, and only then
moves the folder into place, so a failure at any point leaves the old dataset
(if any) as it was.
"""

import contextlib
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from . import returns as R
from .dataset import OfflineDataset, content_hash, flat_names, flat_space, flatten_observations
from .errors import InvalidInputError

__all__ = ["from_minari", "write_minari_dataset", "episode_buffer", "minari_path", "HASH_KEY", "STAGING_PREFIX"]

HASH_KEY = "dtp_content_sha256"   # metadata entry holding content_hash() of the dataset as written
STAGING_PREFIX = ".making-"       # hidden folders of datasets being written: .making-<host>-<pid>-<random>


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


def from_minari(minari_dataset, observation_names=None, progress=False):
    """Convert a ``minari.MinariDataset`` into an :class:`OfflineDataset`.

    Parameters
    ----------
    minari_dataset : minari.MinariDataset
    observation_names : sequence of str, optional
        Defaults to the names stored by dtp-course, else ``obs/0``, ``obs/1``, ...
    """
    from tqdm.auto import tqdm

    spec = minari_dataset.spec
    metadata = minari_dataset.storage.metadata
    obs_space, act_space = spec.observation_space, spec.action_space
    parts = {k: [] for k in ("obs", "next_obs", "act", "rew", "term", "trunc", "start")}
    for episode in tqdm(minari_dataset.iterate_episodes(), total=spec.total_episodes,
                        desc="reading episodes", disable=not progress):
        obs = flatten_observations(obs_space, episode.observations)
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
    from gymnasium import spaces

    if isinstance(act_space, spaces.Discrete):
        actions = arrays["act"].astype(np.int64).reshape(-1)
    else:
        actions = arrays["act"].astype(np.float32).reshape(len(arrays["rew"]), -1)
    env_spec = getattr(spec, "eval_env_spec", None) or spec.env_spec
    names = observation_names or metadata.get("dtp_observation_names") or flat_names(obs_space)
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
        observation_space=flat_space(obs_space),
        action_space=act_space,
        observation_names=tuple(names),
        ref_min_score=metadata.get("ref_min_score"),
        ref_max_score=metadata.get("ref_max_score"),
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


def new_staging_folder(root):
    """A hidden folder in ``root`` named after this process; raises OSError at once if ``root`` is read-only."""
    root = Path(root)
    root.mkdir(parents=True, exist_ok=True)
    return Path(tempfile.mkdtemp(prefix=f"{STAGING_PREFIX}{_host()}-{os.getpid()}-", dir=root))


def _host():
    import socket

    return socket.gethostname().replace("-", "_") or "host"


def write_minari_dataset(root, dataset_id, episodes, env_id, ref_min_score, ref_max_score,
                         description, algorithm_name, extra_metadata=None, staging=None):
    """Write ``episodes`` as Minari dataset ``dataset_id`` under ``root``, atomically.

    The dataset is built in a hidden staging folder inside ``root``, read back
    and hashed (:data:`HASH_KEY` in its metadata), and moved into place only
    then. An existing dataset of that id is replaced only once the new one is
    complete; if the swap fails, the old one is put back.

    Returns
    -------
    pathlib.Path of the dataset folder (``root / dataset_id``).
    """
    import minari

    root = Path(root)
    final = root / dataset_id
    staging = Path(staging) if staging is not None else new_staging_folder(root)
    staging.mkdir(parents=True, exist_ok=True)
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
                code_permalink="dtp_course/recipes.py",
                ref_min_score=ref_min_score,
                ref_max_score=ref_max_score,
                description=description,
            )
            if extra_metadata:
                dataset.storage.update_metadata(extra_metadata)
            written = from_minari(minari.load_dataset(dataset_id))  # the check: it reads back as a dataset
            dataset.storage.update_metadata({HASH_KEY: content_hash(written)})
        # Namespace folders (with Minari's namespace_metadata.json) first, then the dataset.
        for source in sorted(staging.glob("**/namespace_metadata.json")):
            target = root / source.relative_to(staging)
            if not target.exists():
                target.parent.mkdir(parents=True, exist_ok=True)
                shutil.copy(source, target)
        final.parent.mkdir(parents=True, exist_ok=True)
        _swap_into_place(staging / dataset_id, final, staging)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return final


def _swap_into_place(new, final, staging):
    """Move folder ``new`` to ``final``; an existing ``final`` is parked in ``staging`` until the move succeeded."""
    parked = None
    if final.exists():
        parked = staging / "previous"
        os.replace(final, parked)
    try:
        os.replace(new, final)
    except BaseException:
        if parked is not None and not final.exists():
            os.replace(parked, final)
        raise


def remove_stale_staging(root):
    """Delete staging folders left by processes of this host that no longer run (a SIGKILL, a power cut).

    Folders of other hosts (a store on shared storage) are left alone: their processes cannot be seen from here.
    """
    root = Path(root)
    if not root.is_dir():
        return
    for folder in root.glob(f"{STAGING_PREFIX}{_host()}-*"):
        try:
            pid = int(folder.name[len(f"{STAGING_PREFIX}{_host()}-"):].split("-", 1)[0])
        except ValueError:
            continue
        if not _alive(pid):
            shutil.rmtree(folder, ignore_errors=True)


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
