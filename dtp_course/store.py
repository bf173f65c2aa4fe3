"""The local dataset store: load a dataset by id, making ours on first use.

``load_dataset(dataset_id)`` looks in the store folder (see
:func:`dtp_course.config.datasets_root`). A dataset this project can make
(:func:`dtp_course.recipes.recipes`) is generated there on first use; any
other id can be fetched by Minari with ``download=True`` when a network is
available. This is the only module that reads recipes.

Every write is atomic (:func:`dtp_course.minari_io.write_minari_dataset`):
the dataset appears only once complete and checked, and ``overwrite`` keeps the
old one until the new one is in place. Two processes making the same id take
turns on a lock file; the second finds the first's dataset and reuses it.
Each dataset we write carries a content hash, checked on every load.
"""

import contextlib
import fcntl
import re
import shutil
import time

from .config import datasets_root, pick, quick_mode
from .dataset import content_hash
from .errors import CorruptFileError, DatasetUnavailableError, InvalidInputError, UnknownDatasetError
from .minari_io import HASH_KEY, episode_buffer, from_minari, minari_path, new_staging_folder, \
    remove_stale_staging, write_minari_dataset

__all__ = ["load_dataset", "make_dataset", "list_datasets", "is_on_disk", "known_ids"]

ID_PATTERN = re.compile(r"^(?:[A-Za-z0-9_.\-]+/)*[A-Za-z0-9_.\-]+-v\d+$")


def known_ids():
    """Ids of the datasets this project can make, sorted."""
    from .recipes import recipes

    return sorted(recipes())


def _recipe(dataset_id):
    from .recipes import recipes

    return recipes().get(dataset_id)


def _check_id(dataset_id):
    if not isinstance(dataset_id, str) or not ID_PATTERN.match(dataset_id):
        raise InvalidInputError(
            f"a dataset id looks like 'namespace/name-v0', with a version at the end (got {dataset_id!r}). "
            f"Known ids: {', '.join(known_ids())}")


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
    return sorted(set(known_ids()) | local)


@contextlib.contextmanager
def _lock(root, dataset_id):
    """An exclusive lock on ``dataset_id`` in ``root``, held while one process makes it."""
    locks = root / ".locks"
    locks.mkdir(parents=True, exist_ok=True)
    with open(locks / (dataset_id.replace("/", "__") + ".lock"), "w") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def make_dataset(dataset_id, overwrite=False, progress=True):
    """Generate one of this project's datasets into the local store.

    Sizes follow quick mode (``DTP_QUICK=1``). Writing is atomic: the
    dataset appears only once complete; with ``overwrite`` the old one stays
    until the new one replaces it.

    Returns
    -------
    pathlib.Path of the dataset folder.
    """
    _check_id(dataset_id)
    recipe = _recipe(dataset_id)
    if recipe is None:
        raise UnknownDatasetError(f"dtp-course cannot make {dataset_id!r}. It can make: {', '.join(known_ids())}")
    if recipe.missing():
        raise DatasetUnavailableError(f"{dataset_id} is made from {recipe.missing()[0]}, which is not there yet (the SAC "
                       "demonstrator's export: see data/cards/locomotion.md)")
    root = datasets_root()
    for part in recipe.concatenate:  # made first, each under its own lock
        if not is_on_disk(part):
            make_dataset(part, progress=progress)
    try:
        staging = new_staging_folder(root)  # fails now, not after the generation, if the store is read-only
    except OSError as error:
        raise DatasetUnavailableError(f"cannot write datasets to {root} ({error.strerror}); "
                                      "set MINARI_DATASETS_PATH to a folder you can write") from None
    try:
        with _lock(root, dataset_id):
            remove_stale_staging(root)
            if is_on_disk(dataset_id) and not overwrite:
                return root / dataset_id  # another process made it while we waited
            return _generate(recipe, root, staging, progress)
    finally:
        shutil.rmtree(staging, ignore_errors=True)


def _generate(recipe, root, staging, progress):
    import gymnasium as gym

    from .demonstrators import RandomPolicy
    from .rollout import rollout_episodes

    dataset_id = recipe.dataset_id
    action_space = gym.make(recipe.env_id).action_space
    started = time.perf_counter()
    if recipe.concatenate:
        parts = [load_dataset(part, progress=progress) for part in recipe.concatenate]
        episodes = [episode_buffer(i, *arrays) for i, arrays in enumerate(
            arrays for part in parts for arrays in part.iter_episodes())]
        behaviour_name = dataset_id.split("/")[-1].rsplit("-v", 1)[0]
    elif recipe.build is not None:
        episodes = recipe.build(recipe.seed, progress=progress)
        behaviour_name = dataset_id.split("/")[-1].rsplit("-v", 1)[0]
    else:
        behaviour = recipe.make_behaviour(action_space)
        behaviour_name = type(behaviour).__name__
        episodes = rollout_episodes(recipe.env_id, behaviour, pick(recipe.n_episodes, recipe.quick_episodes),
                                    seed=recipe.seed, progress=progress, desc=f"making {dataset_id}")
    generation_seconds = time.perf_counter() - started
    # References use seeds the data episodes never saw.
    ref_seed = recipe.seed + 1_000_000 if recipe.reference_seed is None else recipe.reference_seed
    n_ref = pick(*recipe.reference_episodes)
    expert = recipe.make_expert()
    if recipe.references is not None:  # fixed by definition (kitchen: 0 and 4 tasks)
        ref_min, ref_max = recipe.references
    else:
        ref_min = _reference(recipe.env_id, RandomPolicy(action_space), "random", n_ref, ref_seed)
        ref_max = _reference(recipe.env_id, expert, repr(expert), n_ref, ref_seed)
    return write_minari_dataset(
        root, dataset_id, episodes, recipe.env_id, ref_min, ref_max,
        description=recipe.description,
        algorithm_name=f"{behaviour_name} ({getattr(expert, '__name__', 'expert')})",
        extra_metadata={
            "dtp_observation_names": list(recipe.observation_names),
            "dtp_seed": recipe.seed,
            "dtp_quick_mode": quick_mode(),
            "dtp_generation_seconds": round(generation_seconds, 2),
            "dtp_steps": int(sum(len(episode.rewards) for episode in episodes)),
        },
        staging=staging / "dataset",
    )


_REFERENCES = {}


def _reference(env_id, policy, name, n_episodes, seed):
    """Mean return of a reference policy, computed once per process (datasets of one robot share it)."""
    from .rollout import mean_return

    key = (env_id, name, n_episodes, seed)
    if key not in _REFERENCES:
        _REFERENCES[key] = mean_return(env_id, policy, n_episodes, seed)
    return _REFERENCES[key]


def load_dataset(dataset_id, download=False, progress=True, verify=True):
    """Load a Minari dataset as flat arrays, making or downloading it if needed.

    Parameters
    ----------
    dataset_id : str
        ``namespace/name-v0``; see :func:`list_datasets`.
    download : bool
        For ids this project cannot make, let Minari download them.
    progress : bool
        Show a progress bar while generating.
    verify : bool
        Check the content hash stored when we wrote the dataset (datasets
        from elsewhere have none and are not checked).

    Returns
    -------
    OfflineDataset
    """
    import minari

    _check_id(dataset_id)
    root = datasets_root()
    if not is_on_disk(dataset_id):
        if _recipe(dataset_id) is not None:
            make_dataset(dataset_id, progress=progress)
        elif download:
            _download(dataset_id, root)
        else:
            raise UnknownDatasetError(
                f"no dataset {dataset_id!r} in {root}, and dtp-course cannot make it. "
                f"Known ids: {', '.join(list_datasets())}. For a Minari remote dataset pass "
                "download=True (needs a network), or copy its folder into that store."
            )
    remake = (f"Delete {root / dataset_id} and load it again (it will be regenerated)"
              if _recipe(dataset_id) is not None else f"Delete {root / dataset_id} and copy or download it again")
    try:
        with minari_path(root):
            minari_dataset = minari.load_dataset(dataset_id)
            dataset = from_minari(minari_dataset)
            stored_hash = minari_dataset.storage.metadata.get(HASH_KEY)
    except (InvalidInputError, UnknownDatasetError):
        raise
    except Exception as error:
        raise CorruptFileError(
            f"dataset {dataset_id!r} at {root / dataset_id} cannot be read ({type(error).__name__}: {error}). "
            f"{remake}.") from error
    if verify and stored_hash is not None and content_hash(dataset) != stored_hash:
        raise CorruptFileError(f"dataset {dataset_id!r} at {root / dataset_id} has changed since it was written "
                               f"(its content hash does not match). {remake}, or run "
                               f"`dtp-course datasets make {dataset_id} --overwrite`.")
    return dataset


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
                f"{root}, or use one of the datasets dtp-course makes: {', '.join(known_ids())}"
            ) from error
