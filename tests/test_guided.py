"""The critic-guided tree policy: samples around the tree's action, keeps the critic's favourite."""

from types import SimpleNamespace

import numpy as np
import pytest
from gymnasium import spaces

from dtp_course import evaluate, load_dataset
from dtp_course.baselines import train_baseline
from dtp_course.errors import InvalidInputError
from dtp_course.guided import CriticGuided


class FixedPolicy:
    """Always proposes 0.0 in a 2-D box [-1, 1]^2."""

    action_space_ = spaces.Box(-1.0, 1.0, (2,), np.float32)

    def reset(self, target_return=None):
        return self

    def act(self, observations):
        return np.zeros((len(observations), 2), np.float32)

    def observe(self, reward):
        return self


def critic_preferring(target):
    """A stand-in critic whose value is highest at ``target``."""
    def predict_value(states, actions):
        return -np.linalg.norm(actions - target, axis=1)
    return SimpleNamespace(algo_=SimpleNamespace(predict_value=predict_value))


def test_picks_the_sample_the_critic_values_most():
    guided = CriticGuided(FixedPolicy(), critic_preferring(np.array([0.3, -0.3])), n_samples=200, std=0.2, seed=0)
    actions = guided.reset().act(np.zeros((4, 5), np.float32))
    assert actions.shape == (4, 2)
    assert np.all(np.abs(actions - [0.3, -0.3]) < 0.15)  # the best of 200 draws lands near the critic's optimum


def test_samples_are_clipped_and_seeded():
    guided = CriticGuided(FixedPolicy(), critic_preferring(np.array([5.0, 5.0])), n_samples=10, std=3.0, seed=1)
    first = guided.reset().act(np.zeros(5, np.float32))
    assert first.shape == (2,) and np.all(first <= 1.0) and np.all(first >= -1.0)
    np.testing.assert_array_equal(guided.reset().act(np.zeros(5, np.float32)), first)


def test_zero_noise_keeps_the_tree_action():
    guided = CriticGuided(FixedPolicy(), critic_preferring(np.array([0.9, 0.9])), n_samples=10, std=0.0)
    np.testing.assert_array_equal(guided.reset().act(np.zeros((3, 5), np.float32)), np.zeros((3, 2)))


def test_bad_settings_and_discrete_policies_are_refused():
    with pytest.raises(InvalidInputError, match="n_samples"):
        CriticGuided(FixedPolicy(), critic_preferring(0), n_samples=0)
    discrete = SimpleNamespace(action_space_=spaces.Discrete(2))
    with pytest.raises(InvalidInputError, match="continuous"):
        CriticGuided(discrete, critic_preferring(0))


def test_with_a_real_iql_critic_on_pendulum(tmp_path, monkeypatch):
    """A real d3rlpy IQL critic: each chosen action is the candidate the critic values most, and the guided
    policy's actions differ from the tree's (the critic changes what the tree would do)."""
    from dtp_course import RWDTP

    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    data = load_dataset("dtp/pendulum/medium-v0", progress=False)
    tree = RWDTP(gamma=0.99, p=4.0, n_estimators=20, max_depth=6, verbose=False).fit(data)
    critic = train_baseline("iql", data, steps=50, seconds=60, batch_size=64, progress=False)
    guided = CriticGuided(tree, critic, n_samples=10, std=0.2, seed=3)
    states = np.asarray(data.observations[:64])
    chosen = guided.reset().act(states)

    rng = np.random.default_rng(3)   # the candidates CriticGuided drew: same seed, same order
    proposal = tree.act(states)
    candidates = np.clip(proposal[:, None, :] + 0.2 * rng.normal(size=(64, 10, 1)), -2.0, 2.0).astype(np.float32)
    values = critic.algo_.predict_value(np.repeat(states, 10, axis=0), candidates.reshape(640, 1)).reshape(64, 10)
    np.testing.assert_array_equal(chosen, candidates[np.arange(64), values.argmax(axis=1)])
    assert np.abs(chosen - proposal).max() > 0.01

    result = evaluate(guided, data, episodes=2, seed=0, progress=False)
    assert result.returns.shape == (2,) and np.all(result.lengths == 200)


def test_a_grid_keeps_its_iql_critic_and_reads_the_same_one_back(tmp_path, monkeypatch):
    """A wall-clock budget does not give the same gradient steps twice, so a grid keeps each critic on disk:
    a second process (here: a fresh memo) gets the critic the first one trained, not a new one."""
    from dtp_course.experiments import grid

    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    monkeypatch.setattr("dtp_course.fit_cache.models_root", lambda: tmp_path / "models")
    data = load_dataset("dtp/pendulum/medium-v0", progress=False)
    cell = {"dataset_id": data.dataset_id, "algorithm": "iql", "seed": 0, "steps": 30, "seconds": 60}
    first, _ = grid.cell_policy(data, cell, grid.FitMemo())
    saved = sorted(p.name for p in (tmp_path / "models").glob("*iql*"))
    assert saved and any(name.endswith(".d3") for name in saved)
    again, _ = grid.cell_policy(data, cell, grid.FitMemo())
    states, actions = np.asarray(data.observations[:32]), np.asarray(data.actions[:32], dtype=np.float32)
    np.testing.assert_allclose(again.algo_.predict_value(states, actions), first.algo_.predict_value(states, actions),
                               rtol=1e-6)
    assert again.steps_ == first.steps_
