import json

import numpy as np
from gymnasium import spaces
import pytest

from dtp_course import RCDTP, RWDTP, evaluate, load_dataset, load_policy
from dtp_course.errors import (
    CorruptFileError,
    EnvironmentMismatchError,
    InvalidInputError,
    NotFittedError,
)
from dtp_course.policies import rcdtp_features, rwdtp_weights

FAST = dict(n_estimators=20, max_depth=4, verbose=False)


def test_rwdtp_weights_are_scaled_discounted_returns_to_the_p():
    rewards = np.array([0.0, 1.0, 0.0, 0.0])
    starts = np.array([True, False, True, False])
    # R with gamma = 1: [1, 1, 0, 0] -> Rtilde = [1, 1, 0, 0]
    np.testing.assert_allclose(rwdtp_weights(rewards, starts, 1.0, 2.0), [1.0, 1.0, 0.0, 0.0])
    # gamma = 0.5: R = [0.5, 1, 0, 0] -> Rtilde = [0.5, 1, 0, 0] -> ** 2
    np.testing.assert_allclose(rwdtp_weights(rewards, starts, 0.5, 2.0), [0.25, 1.0, 0.0, 0.0])


def test_rcdtp_features_are_state_then_return_to_go_then_timestep():
    features = rcdtp_features(np.array([[1.0, 2.0]]), np.array([30.0]), np.array([4]))
    np.testing.assert_array_equal(features, [[1.0, 2.0, 30.0, 4.0]])


def test_return_weighting_prefers_high_return_actions(line_dataset):
    x = np.array([[-0.8], [-0.4], [0.4], [0.8]], dtype=np.float32)
    weighted = RWDTP(p=1.0, **FAST).fit(line_dataset).predict(x)
    cloned = RWDTP(p=0.0, **FAST).fit(line_dataset).predict(x)
    # Good episodes act a = -x (weight 1), bad ones a = +x (weight 0): RWDTP follows the good.
    np.testing.assert_allclose(weighted[:, 0], -x[:, 0], atol=0.1)
    # Behaviour cloning averages the two: a close to 0.
    np.testing.assert_allclose(cloned[:, 0], 0.0, atol=0.15)


def test_continuous_actions_are_clipped_to_the_action_space(line_dataset):
    """The trees fitted on a = +-x predict up to about 1; a narrower space must cut them to its bounds."""
    import dataclasses

    narrow = spaces.Box(-0.5, 0.5, (1,), np.float32)
    data = dataclasses.replace(line_dataset, actions=np.clip(line_dataset.actions, -1.0, 1.0))
    policy = RWDTP(p=4.0, **FAST).fit(data)
    states = np.linspace(-1, 1, 41, dtype=np.float32)[:, None]
    raw = policy.model_.predict(states).reshape(-1, 1)
    assert np.abs(raw).max() > 0.6   # unclipped, the trees leave the narrow box
    policy.action_space_ = narrow
    policy._flat_trees = None
    for actions in (policy.predict(states), policy.act(states)):
        assert actions.shape == (41, 1) and actions.dtype == np.float32
        np.testing.assert_allclose(actions, np.clip(raw, -0.5, 0.5), rtol=0, atol=1e-6)


def test_fitted_attributes_are_set(line_dataset):
    policy = RCDTP(**FAST).fit(line_dataset)
    assert policy.feature_names_ == ("x", "return-to-go", "timestep")
    assert policy.feature_importances_.shape == (3,)
    assert policy.fit_time_ > 0
    assert policy.max_return_ == 25.0


def test_rcdtp_observe_decrements_target(line_dataset):
    policy = RCDTP(**FAST).fit(line_dataset).reset(target_return=10.0)
    policy.observe(3.0)
    policy.observe(-1.0)
    np.testing.assert_allclose(policy.target_return, [8.0])
    np.testing.assert_array_equal(policy.timestep, [2])


def test_rcdtp_act_uses_current_target_and_timestep(line_dataset):
    policy = RCDTP(**FAST).fit(line_dataset).reset(target_return=25.0)
    obs = np.array([0.5], dtype=np.float32)
    policy.observe(1.0)
    expected = policy.predict(obs[None], returns_to_go=[24.0], timesteps=[1])[0]
    np.testing.assert_array_equal(policy.act(obs), expected)


def test_rcdtp_reset_defaults_to_best_return_in_data(line_dataset):
    policy = RCDTP(**FAST).fit(line_dataset).reset()
    np.testing.assert_allclose(policy.target_return, [25.0])


def test_rcdtp_batched_reset_needs_one_target_per_env(line_dataset):
    policy = RCDTP(**FAST).fit(line_dataset).reset(target_return=[1.0, 2.0])
    with pytest.raises(InvalidInputError, match="one target per environment"):
        policy.act(np.zeros((3, 1), dtype=np.float32))


def test_discrete_fit_reaches_expert_on_cartpole_quick():
    dataset = load_dataset("dtp/cartpole/medium-v0", progress=False)
    policy = RWDTP(n_estimators=50, max_depth=8, verbose=False).fit(dataset)
    action = policy.act(dataset.observations[0])
    assert isinstance(action, np.integer) and action in (0, 1)
    assert evaluate(policy, dataset, episodes=5, progress=False).mean_return >= 475


@pytest.mark.parametrize("cls", [RWDTP, RCDTP])
@pytest.mark.parametrize("dataset_id", ["dtp/cartpole/medium-v0", "dtp/pendulum/medium-v0"])
def test_save_load_gives_identical_actions(tmp_path, cls, dataset_id):
    dataset = load_dataset(dataset_id, progress=False)
    policy = cls(**FAST).fit(dataset)
    path = policy.save(tmp_path / "policy.json")
    loaded = cls.load(path)
    obs = dataset.observations[:200]
    if cls is RWDTP:
        np.testing.assert_array_equal(loaded.predict(obs), policy.predict(obs))
    else:
        rtg, t = np.full(200, 100.0), dataset.timesteps[:200]
        np.testing.assert_array_equal(loaded.predict(obs, rtg, t), policy.predict(obs, rtg, t))
        assert loaded.max_return_ == policy.max_return_
    assert loaded.feature_names_ == policy.feature_names_
    assert loaded.env_id_ == dataset.env_id


def test_same_seed_gives_same_policy(line_dataset):
    x = np.linspace(-1, 1, 50, dtype=np.float32)[:, None]
    first = RWDTP(seed=3, subsample=0.5, **FAST).fit(line_dataset).predict(x)
    second = RWDTP(seed=3, subsample=0.5, **FAST).fit(line_dataset).predict(x)
    np.testing.assert_array_equal(first, second)


def test_unfitted_policy_says_call_fit():
    with pytest.raises(NotFittedError, match="This RWDTP instance is not fitted yet. Call 'fit'"):
        RWDTP().act(np.zeros(4))


def test_wrong_observation_shape_at_act_is_refused(line_dataset):
    policy = RWDTP(**FAST).fit(line_dataset)
    with pytest.raises(InvalidInputError, match=r"expected an observation of shape \(1,\)"):
        policy.act(np.zeros(3))


def test_nan_observation_at_act_is_refused(line_dataset):
    policy = RWDTP(**FAST).fit(line_dataset)
    with pytest.raises(InvalidInputError, match="NaN or inf"):
        policy.act(np.array([np.nan]))


def test_negative_p_is_refused_at_fit(line_dataset):
    with pytest.raises(InvalidInputError, match=r"p must be >= 0 \(got -1.0\); p = 0 is behaviour cloning"):
        RWDTP(p=-1.0).fit(line_dataset)


@pytest.mark.parametrize("gamma", [0.0, 1.01])
def test_gamma_outside_zero_one_is_refused_at_fit(line_dataset, gamma):
    with pytest.raises(InvalidInputError, match="gamma must be in"):
        RWDTP(gamma=gamma).fit(line_dataset)


def test_bad_tree_count_is_refused(line_dataset):
    with pytest.raises(InvalidInputError, match="n_estimators must be a positive integer"):
        RWDTP(n_estimators=0).fit(line_dataset)


def test_corrupted_policy_file_is_refused(tmp_path, line_dataset):
    path = RWDTP(**FAST).fit(line_dataset).save(tmp_path / "policy.json")
    path.write_text(path.read_text()[:200])  # truncated
    with pytest.raises(CorruptFileError, match="not a readable dtp-course policy file"):
        load_policy(path)


def test_policy_file_with_broken_model_is_refused(tmp_path, line_dataset):
    path = RWDTP(**FAST).fit(line_dataset).save(tmp_path / "policy.json")
    document = json.loads(path.read_text())
    document["model"] = document["model"][:100]
    path.write_text(json.dumps(document))
    with pytest.raises(CorruptFileError, match="tree model inside is damaged"):
        load_policy(path)


def test_loading_a_policy_for_another_environment_is_refused(tmp_path, line_dataset):
    path = RWDTP(**FAST).fit(line_dataset).save(tmp_path / "policy.json")
    with pytest.raises(EnvironmentMismatchError, match="trained on 'test/line-v0' for Toy-v0, not CartPole-v1"):
        RWDTP.load(path, env_id="CartPole-v1")


def test_loading_rcdtp_file_as_rwdtp_is_refused(tmp_path, line_dataset):
    path = RCDTP(**FAST).fit(line_dataset).save(tmp_path / "policy.json")
    with pytest.raises(CorruptFileError, match="holds a RCDTP, not a RWDTP"):
        RWDTP.load(path)


def test_evaluating_in_another_environment_is_refused():
    policy = RWDTP(**FAST).fit(load_dataset("dtp/cartpole/medium-v0", progress=False))
    with pytest.raises(EnvironmentMismatchError):
        evaluate(policy, "Pendulum-v1", episodes=1, progress=False)
