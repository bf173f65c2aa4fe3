"""d3rlpy baselines behind the evaluate protocol, with their budgets honoured (tiny budgets, quick data)."""

import numpy as np
import pytest

from dtp_course import evaluate, load_dataset
from dtp_course.baselines import to_mdp_dataset, train_baseline
from dtp_course.errors import InvalidInputError


@pytest.fixture(scope="module")
def pendulum(tmp_path_factory):
    with pytest.MonkeyPatch.context() as patch:  # a private store, as the `store` fixture, once per module
        patch.setenv("MINARI_DATASETS_PATH", str(tmp_path_factory.mktemp("store") / "minari"))
        yield load_dataset("dtp/pendulum/medium-v0", progress=False)


def test_mdp_dataset_keeps_our_episodes(pendulum):
    mdp = to_mdp_dataset(pendulum)
    assert mdp.size() == pendulum.n_episodes
    assert [episode.size() for episode in mdp.episodes] == [200] * pendulum.n_episodes
    assert not any(episode.terminated for episode in mdp.episodes)  # Pendulum episodes are time limits


@pytest.mark.parametrize("name", ["bc", "iql", "dt"])
def test_baselines_train_within_budget_and_evaluate(pendulum, name):
    policy = train_baseline(name, pendulum, steps=20, seconds=600, batch_size=32, progress=False)
    assert policy.steps_ == 20 and policy.fit_time_ < 600  # the step budget ends it (a busy CPU may take a minute)
    result = evaluate(policy, pendulum, episodes=2, seed=0, progress=False)
    assert result.returns.shape == (2,) and np.all(result.lengths == 200)
    action = policy.reset().act(pendulum.observations[0])
    assert action.shape == (1,) and -2.0 <= action[0] <= 2.0


def test_wall_clock_budget_stops_training(pendulum):
    policy = train_baseline("bc", pendulum, steps=10**6, seconds=1.0, batch_size=32, progress=False)
    assert 0 < policy.steps_ < 10**6 and policy.fit_time_ < 30


def test_the_same_seed_and_step_budget_give_the_same_critic(pendulum):
    # iql-test's critics train to a step budget for this (a wall-clock budget gives other steps on a busy machine)
    first, second = (train_baseline("iql", pendulum, steps=30, seconds=600, batch_size=32, seed=3, progress=False)
                     for _ in range(2))
    other = train_baseline("iql", pendulum, steps=30, seconds=600, batch_size=32, seed=4, progress=False)
    states, actions = pendulum.observations[:64], pendulum.actions[:64]
    values = [policy.algo_.predict_value(states, actions) for policy in (first, second, other)]
    assert np.array_equal(values[0], values[1]) and not np.allclose(values[0], values[2])


def test_a_suspended_process_keeps_its_training_budget(pendulum, monkeypatch):
    # part-way through the run the clock jumps by 20 minutes, as it does for a process stopped with kill -STOP
    from dtp_course import baselines

    real, calls = baselines._clock, {"n": 0}

    def clock():
        calls["n"] += 1
        return real() + (1200.0 if calls["n"] > 12 else 0.0)

    monkeypatch.setattr(baselines, "_clock", clock)
    policy = train_baseline("bc", pendulum, steps=20, seconds=300, batch_size=32, progress=False)
    assert policy.stopped_ == "steps" and policy.steps_ == 20, "the jump is a suspension, not training"
    assert 1200 <= policy.suspended_seconds_ < 1260 and policy.fit_time_ < 60


def test_unknown_baseline_is_refused(pendulum):
    with pytest.raises(InvalidInputError, match="unknown baseline"):
        train_baseline("ppo", pendulum)


def test_validation_keeps_a_curve_stops_on_a_plateau_and_restores_the_best(pendulum):
    scores = iter([1.0, 3.0, 2.0, 2.5, 9.0])            # best at the 2nd validation, then two without a gain
    probe = pendulum.observations[:8]
    seen = []

    def validate(policy):
        seen.append(policy.act(probe))
        return next(scores)

    policy = train_baseline("bc", pendulum, steps=1000, seconds=600, batch_size=32, progress=False,
                            validate=validate, validate_every=10, patience=2)
    assert [row["step"] for row in policy.curve_] == [10, 20, 30, 40] and policy.stopped_ == "plateau"
    assert policy.best_step_ == 20 and policy.steps_ == 40
    np.testing.assert_allclose(policy.act(probe), seen[1], rtol=1e-6)     # the parameters of step 20, not 40
    assert not np.allclose(seen[1], seen[3])
    assert all(row["train_seconds"] <= policy.fit_time_ + 0.01 for row in policy.curve_)   # rounded to 0.01 s


def test_validation_settings_are_checked(pendulum):
    with pytest.raises(InvalidInputError):
        train_baseline("bc", pendulum, steps=10, validate=lambda p: 0.0, validate_every=0, progress=False)
    with pytest.raises(InvalidInputError):
        train_baseline("bc", pendulum, steps=10, validate=lambda p: 0.0, patience=0, progress=False)


def test_a_saved_baseline_loads_and_acts_the_same(pendulum, tmp_path):
    from dtp_course.baselines import load_baseline

    policy = train_baseline("bc", pendulum, steps=20, batch_size=32, progress=False,
                            validate=lambda p: 0.0, validate_every=10)
    path = policy.save(tmp_path / "bc.d3")
    loaded = load_baseline(path, pendulum)
    probe = pendulum.observations[:5]
    np.testing.assert_allclose(loaded.act(probe), policy.act(probe), rtol=1e-6)
    assert loaded.steps_ == policy.steps_ and loaded.curve_ == policy.curve_ and loaded.fit_time_ == policy.fit_time_
    other = type("Other", (), {"dataset_id": "dtp/cartpole/medium-v0"})()
    with pytest.raises(InvalidInputError, match="trained on"):
        load_baseline(path, other)
    with pytest.raises(InvalidInputError, match="no saved baseline"):
        load_baseline(tmp_path / "missing.d3", pendulum)
