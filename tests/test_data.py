import os
from pathlib import Path

import gymnasium as gym
import minari
import numpy as np
import pytest
from gymnasium import spaces
from minari.data_collector import EpisodeBuffer

from dtp_course import OfflineDataset, list_datasets, load_dataset, make_dataset
from dtp_course.errors import (
    CorruptFileError,
    DatasetUnavailableError,
    InvalidInputError,
    UnknownDatasetError,
)
from dtp_course.evaluation import normalized_score
from dtp_course.minari_io import minari_path


def test_load_dataset_generates_a_real_minari_dataset(store):
    dataset = load_dataset("dtp/cartpole/medium-v0", progress=False)
    assert (store / "dtp/cartpole/medium-v0/data/metadata.json").exists()
    with minari_path(store):
        raw = minari.load_dataset("dtp/cartpole/medium-v0")
    assert raw.total_steps == len(dataset)
    assert raw.total_episodes == dataset.n_episodes
    assert dataset.env_id == "CartPole-v1"
    assert dataset.observation_names[2] == "pole angle"
    assert dataset.ref_min_score < 50 < 450 < dataset.ref_max_score  # random ~20, expert 500


def test_same_seed_gives_same_dataset(tmp_path, monkeypatch):
    arrays = []
    for name in ("first", "second"):
        monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / name))
        dataset = load_dataset("dtp/pendulum/medium-v0", progress=False)
        arrays.append((dataset.observations, dataset.actions, dataset.rewards, dataset.ref_min_score))
    for first, second in zip(*arrays):
        np.testing.assert_array_equal(first, second)


def test_flat_arrays_line_up_with_episodes(store):
    dataset = load_dataset("dtp/pendulum/medium-v0", progress=False)
    assert dataset.observations.shape == (len(dataset), 3)
    assert dataset.actions.shape == (len(dataset), 1)
    assert dataset.timesteps[dataset.episode_starts].max() == 0
    assert dataset.timesteps.max() == 199  # Pendulum-v1 episodes are 200 steps
    # next_observations are the following step's observations within an episode
    inside = ~np.append(dataset.episode_starts[1:], True)
    np.testing.assert_array_equal(dataset.next_observations[inside], dataset.observations[1:][inside[:-1]])


def test_repr_is_short():
    dataset = OfflineDataset.from_arrays(np.zeros((6, 2)), np.zeros(6, int), np.ones(6),
                                         [1, 0, 0, 1, 0, 0], spaces.Discrete(2), dataset_id="test/toy-v0")
    assert repr(dataset) == "OfflineDataset('test/toy-v0', 6 steps, 2 episodes, obs (2,), act 2 discrete)"


def test_normalized_score_matches_minari(store):
    dataset = load_dataset("dtp/cartpole/medium-v0", progress=False)
    with minari_path(store):
        raw = minari.load_dataset("dtp/cartpole/medium-v0")
    returns = np.array([30.0, 250.0, 500.0])
    np.testing.assert_allclose(
        normalized_score(returns, dataset.ref_min_score, dataset.ref_max_score),
        100 * minari.get_normalized_score(raw, returns),
    )


def test_load_dataset_unknown_id_lists_known_ids(store):
    with pytest.raises(UnknownDatasetError, match="Known ids: dtp/cartpole/medium-v0, .*dtp/hopper/expert-v0.*dtp/pendulum/medium-v0"):
        load_dataset("someone/else-v0")


def test_malformed_id_says_the_form(store):
    with pytest.raises(InvalidInputError, match="looks like .namespace/name-v0."):
        load_dataset("not a dataset id!")


def test_missing_dataset_while_offline_says_what_to_do(store):
    with pytest.raises(DatasetUnavailableError, match="may be offline: copy the dataset folder"):
        load_dataset("D4RL/door/human-v2", download=True)
    assert not (store / "D4RL/door/human-v2").exists()


def test_corrupted_dataset_says_delete_and_reload(store):
    load_dataset("dtp/cartpole/medium-v0", progress=False)
    data_file = store / "dtp/cartpole/medium-v0/data/main_data.hdf5"
    data_file.write_bytes(data_file.read_bytes()[:1000])
    with pytest.raises(CorruptFileError, match="cannot be read .* Delete "):
        load_dataset("dtp/cartpole/medium-v0")


def test_interrupted_generation_leaves_no_dataset_behind(store, monkeypatch):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(minari, "create_dataset_from_buffers", interrupted)
    with pytest.raises(KeyboardInterrupt):
        make_dataset("dtp/cartpole/medium-v0", progress=False)
    assert not (store / "dtp/cartpole/medium-v0").exists()
    assert [p.name for p in store.iterdir() if p.name.startswith(".making")] == []


def test_make_unknown_dataset_lists_what_can_be_made(store):
    with pytest.raises(UnknownDatasetError, match="It can make: dtp/cartpole/medium-v0"):
        make_dataset("dtp/nothing-v0")


def _write_foreign_minari_dataset(root, dataset_id, observations_of):
    """A dataset written by plain Minari (not dtp-course), as a genuine download would be."""
    episodes = []
    rng = np.random.default_rng(0)
    for index, length in enumerate((4, 6)):
        episodes.append(EpisodeBuffer(
            id=index, seed=index, observations=observations_of(rng, length + 1),
            actions=rng.uniform(-1, 1, (length, 2)).astype(np.float32),
            rewards=np.arange(length, dtype=np.float64), terminations=np.zeros(length, bool),
            truncations=np.r_[np.zeros(length - 1, bool), True], infos={},
        ))
    observation_space = spaces.Dict({
        "velocity": spaces.Box(-np.inf, np.inf, (2,), np.float32),
        "achieved_goal": spaces.Box(-np.inf, np.inf, (2,), np.float32),
    })
    with minari_path(root):
        minari.create_dataset_from_buffers(
            dataset_id, episodes, observation_space=observation_space,
            action_space=spaces.Box(-1, 1, (2,), np.float32), ref_min_score=0.0, ref_max_score=10.0,
        )


def test_genuine_minari_dataset_with_dict_observations_is_flattened_in_key_order(store):
    def observations_of(rng, n):
        return {"velocity": np.full((n, 2), 7.0, np.float32),
                "achieved_goal": np.arange(2 * n, dtype=np.float32).reshape(n, 2)}

    _write_foreign_minari_dataset(store, "others/dictobs-v0", observations_of)
    assert "others/dictobs-v0" in list_datasets()
    dataset = load_dataset("others/dictobs-v0")
    # gymnasium's Dict sorts keys: achieved_goal first, then velocity
    assert dataset.observation_names == ("achieved_goal/0", "achieved_goal/1", "velocity/0", "velocity/1")
    np.testing.assert_array_equal(dataset.observations[0], [0.0, 1.0, 7.0, 7.0])
    assert len(dataset) == 10 and dataset.n_episodes == 2
    # without an env, Minari stores no reference scores, so scores are NaN
    assert dataset.env_id is None and dataset.ref_max_score is None
    assert np.isnan(dataset.normalized_score([5.0])).all()
    np.testing.assert_array_equal(dataset.timesteps[:5], [0, 1, 2, 3, 0])


def test_nan_in_data_is_refused(store):
    def observations_of(rng, n):
        obs = {"velocity": np.zeros((n, 2), np.float32), "achieved_goal": np.zeros((n, 2), np.float32)}
        obs["velocity"][1, 0] = np.nan
        return obs

    _write_foreign_minari_dataset(store, "others/nans-v0", observations_of)
    with pytest.raises(InvalidInputError, match="observations of dataset 'others/nans-v0' contain NaN or inf"):
        load_dataset("others/nans-v0")


def test_empty_dataset_is_refused():
    with pytest.raises(InvalidInputError, match="is empty"):
        OfflineDataset.from_arrays(np.zeros((0, 2)), np.zeros(0), np.zeros(0), np.zeros(0, bool),
                                   spaces.Discrete(2))


def test_a_recipe_whose_files_are_missing_says_so_and_makes_nothing(store, monkeypatch, tmp_path):
    from dataclasses import replace

    from dtp_course import store as store_module
    from dtp_course.errors import DatasetUnavailableError

    recipe = replace(store_module._recipe("dtp/cartpole/medium-v0"), requires=(tmp_path / "absent-sac.npz",))
    assert recipe.missing() == [tmp_path / "absent-sac.npz"]
    monkeypatch.setattr(store_module, "_recipe", lambda dataset_id: recipe)
    with pytest.raises(DatasetUnavailableError, match="absent-sac.npz"):
        make_dataset("dtp/cartpole/medium-v0", progress=False)
    assert not store.exists() or not any(store.rglob("*.hdf5"))
