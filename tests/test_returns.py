import numpy as np
import pytest

from dtp_course.errors import InvalidInputError
from dtp_course.returns import (
    delay_rewards,
    discounted_returns,
    episode_returns,
    episode_timesteps,
    return_weights,
    returns_to_go,
)

# Two episodes: rewards 1, 2, 3 then 4, 5.
REWARDS = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
STARTS = np.array([True, False, False, True, False])


def naive_discounted_returns(rewards, starts, gamma):
    out, running = np.zeros(len(rewards)), 0.0
    for t in reversed(range(len(rewards))):
        next_is_start = t + 1 == len(rewards) or starts[t + 1]
        running = rewards[t] + (0.0 if next_is_start else gamma * running)
        out[t] = running
    return out


def test_discounted_returns_hand_computed():
    # 1 + .5*2 + .25*3 = 2.75; 2 + .5*3 = 3.5; 3; 4 + .5*5 = 6.5; 5
    np.testing.assert_allclose(discounted_returns(REWARDS, STARTS, 0.5), [2.75, 3.5, 3.0, 6.5, 5.0])


def test_discounted_returns_restart_at_every_episode_boundary():
    rng = np.random.default_rng(1)
    rewards = rng.normal(size=500)
    starts = rng.random(500) < 0.05
    starts[0] = True
    for gamma in (0.5, 0.9, 0.99, 1.0):
        np.testing.assert_allclose(
            discounted_returns(rewards, starts, gamma), naive_discounted_returns(rewards, starts, gamma),
            rtol=1e-9, atol=1e-9,
        )


def test_returns_to_go_hand_computed():
    np.testing.assert_allclose(returns_to_go(REWARDS, STARTS), [6.0, 5.0, 3.0, 9.0, 5.0])


def test_gamma_one_is_returns_to_go():
    np.testing.assert_allclose(discounted_returns(REWARDS, STARTS, 1.0), returns_to_go(REWARDS, STARTS))


def test_episode_timesteps_count_from_zero_per_episode():
    np.testing.assert_array_equal(episode_timesteps(STARTS), [0, 1, 2, 0, 1])


def test_episode_returns_sum_each_episode():
    np.testing.assert_allclose(episode_returns(REWARDS, STARTS), [6.0, 9.0])


def test_return_weights_min_max_then_power():
    np.testing.assert_allclose(return_weights([1.0, 2.0, 3.0], p=2), [0.0, 0.25, 1.0])
    np.testing.assert_allclose(return_weights([-10.0, 0.0, 10.0], p=1), [0.0, 0.5, 1.0])


def test_return_weights_all_equal_gives_ones():
    np.testing.assert_array_equal(return_weights([3.0, 3.0, 3.0], p=5), [1.0, 1.0, 1.0])


def test_return_weights_p_zero_gives_ones():
    np.testing.assert_array_equal(return_weights([1.0, 2.0, 7.0], p=0), [1.0, 1.0, 1.0])


def test_return_weights_negative_p_is_refused():
    with pytest.raises(InvalidInputError, match="p must be >= 0"):
        return_weights([1.0, 2.0], p=-1.0)


def test_delay_rewards_puts_episode_total_on_last_step():
    np.testing.assert_allclose(delay_rewards(REWARDS, STARTS), [0.0, 0.0, 6.0, 0.0, 9.0])


def test_delay_rewards_keeps_episode_returns_and_changes_returns_to_go():
    delayed = delay_rewards(REWARDS, STARTS)
    np.testing.assert_allclose(episode_returns(delayed, STARTS), episode_returns(REWARDS, STARTS))
    np.testing.assert_allclose(returns_to_go(delayed, STARTS), [6.0, 6.0, 6.0, 9.0, 9.0])


@pytest.mark.parametrize("gamma", [0.0, -0.5, 1.5])
def test_gamma_outside_zero_one_is_refused(gamma):
    with pytest.raises(InvalidInputError, match=r"gamma must be in \(0, 1\]"):
        discounted_returns(REWARDS, STARTS, gamma)


def test_stream_must_begin_with_an_episode_start():
    with pytest.raises(InvalidInputError, match="episode_starts\\[0\\] must be True"):
        returns_to_go(REWARDS, ~STARTS)


def test_nan_rewards_are_refused():
    with pytest.raises(InvalidInputError, match="NaN or inf"):
        returns_to_go(np.array([1.0, np.nan]), np.array([True, False]))
