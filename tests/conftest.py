"""Test fixtures. Quick mode and the offline hub are set in the repository's root ``conftest.py``."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

from dtp_course import OfflineDataset


@pytest.fixture
def store(tmp_path, monkeypatch):
    """An empty, private dataset store for one test."""
    root = tmp_path / "minari"
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(root))
    return root.with_name("minari-quick")  # quick mode appends -quick


@pytest.fixture
def line_dataset():
    """A 1-D continuous toy: state x in [-1, 1], good episodes act a = -x, bad ones a = +x.

    Episode return is higher when the action is -x, so return weighting
    should pull the fitted policy towards a = -x.
    """
    rng = np.random.default_rng(0)
    n_episodes, length = 40, 25
    obs = rng.uniform(-1, 1, (n_episodes * length, 1)).astype(np.float32)
    good = np.repeat(np.arange(n_episodes) % 2 == 0, length)
    actions = np.where(good[:, None], -obs, obs)
    rewards = np.where(good, 1.0, 0.0)
    starts = np.zeros(n_episodes * length, bool)
    starts[::length] = True
    return OfflineDataset.from_arrays(
        obs, actions, rewards, starts, spaces.Box(-1.0, 1.0, (1,), np.float32),
        env_id="Toy-v0", dataset_id="test/line-v0", observation_names=["x"],
    )


def _demonstrator_actions(demonstrator, env_id, seed, steps):
    """Actions, shape (steps, act_dim), of ``demonstrator`` driving a fresh ``env_id`` from ``seed``."""
    demonstrator.start_episode(np.random.default_rng(seed))
    env = gym.make(env_id)
    observation, _ = env.reset(seed=seed)
    actions = []
    for _ in range(steps):
        action = demonstrator(observation)
        observation, *_ = env.step(action)
        actions.append(action)
    env.close()
    return np.array(actions)


@pytest.fixture
def demonstrator_actions():
    """``demonstrator_actions(demonstrator, env_id, seed, steps)``: a seeded rollout's actions."""
    return _demonstrator_actions
