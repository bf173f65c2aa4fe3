"""Returns, returns-to-go, timesteps and weights over flat episode streams.

All functions take flat arrays of ``n_steps`` entries covering many episodes
back to back, with ``episode_starts[i]`` True where a new episode begins
(so ``episode_starts[0]`` must be True). They are vectorised: no Python loop
over steps.

Definitions (method sheet, section 1)::

    R_t      = sum_{k=t..T} gamma**(k - t) * r_k      (within one episode)
    RTG_t    = R_t with gamma = 1
    Rtilde_n = (R_n - min R) / (max R - min R)        (min/max over the dataset)
    w_n      = Rtilde_n ** p
"""

import numpy as np

from .errors import InvalidInputError

__all__ = [
    "discounted_returns",
    "returns_to_go",
    "episode_timesteps",
    "episode_ids",
    "episode_returns",
    "return_weights",
    "delay_rewards",
]


def _check_stream(rewards, episode_starts):
    rewards = np.asarray(rewards, dtype=np.float64)
    starts = np.asarray(episode_starts, dtype=bool)
    if rewards.ndim != 1 or starts.shape != rewards.shape:
        raise InvalidInputError(
            f"rewards and episode_starts must be 1-D arrays of the same length "
            f"(got shapes {rewards.shape} and {starts.shape})"
        )
    if rewards.size and not starts[0]:
        raise InvalidInputError(
            "episode_starts[0] must be True: the stream has to begin with an episode start"
        )
    if not np.isfinite(rewards).all():
        raise InvalidInputError("rewards contain NaN or inf; clean the data before computing returns")
    return rewards, starts


def episode_ids(episode_starts):
    """Index of the episode each step belongs to.

    Parameters
    ----------
    episode_starts : array of bool, shape (n_steps,)

    Returns
    -------
    ndarray of int64, shape (n_steps,), values 0 .. n_episodes - 1
    """
    return np.cumsum(np.asarray(episode_starts, dtype=bool)) - 1


def episode_timesteps(episode_starts):
    """Step count within the episode, starting at 0 at each episode start.

    Returns
    -------
    ndarray of int64, shape (n_steps,)
    """
    starts = np.asarray(episode_starts, dtype=bool)
    if starts.size and not starts[0]:
        raise InvalidInputError("episode_starts[0] must be True")
    index = np.arange(starts.size)
    last_start = np.maximum.accumulate(np.where(starts, index, 0))
    return index - last_start


def _episode_end_index(starts):
    """For each step, the index of the last step of its episode."""
    n = starts.size
    start_index = np.flatnonzero(starts)
    ends = np.append(start_index[1:] - 1, n - 1)
    return ends[episode_ids(starts)]


def discounted_returns(rewards, episode_starts, gamma):
    """Discounted return ``R_t = sum_{k>=t} gamma**(k-t) r_k`` within each episode.

    Parameters
    ----------
    rewards : array of float, shape (n_steps,)
    episode_starts : array of bool, shape (n_steps,)
    gamma : float in (0, 1]

    Returns
    -------
    ndarray of float64, shape (n_steps,)
    """
    rewards, starts = _check_stream(rewards, episode_starts)
    if not 0.0 < gamma <= 1.0:
        raise InvalidInputError(f"gamma must be in (0, 1] (got {gamma}); gamma = 1 is the return-to-go")
    if gamma == 1.0:
        return returns_to_go(rewards, starts)
    from scipy.signal import lfilter  # imported here: scipy.signal alone costs about a second

    # Discounted sum over the whole stream, right to left: y_t = r_t + gamma * y_{t+1}.
    stream = lfilter([1.0], [1.0, -gamma], rewards[::-1])[::-1]
    # Remove what leaked in from later episodes: y_t = R_t + gamma**(end - t + 1) * y_{end + 1}.
    end = _episode_end_index(starts)
    after_end = np.append(stream, 0.0)[end + 1]
    return stream - gamma ** (end - np.arange(rewards.size) + 1) * after_end


def returns_to_go(rewards, episode_starts):
    """Undiscounted return-to-go ``RTG_t = sum_{k>=t} r_k`` within each episode.

    Returns
    -------
    ndarray of float64, shape (n_steps,)
    """
    rewards, starts = _check_stream(rewards, episode_starts)
    total_before = np.concatenate([[0.0], np.cumsum(rewards)])  # total_before[i] = sum r[:i]
    end = _episode_end_index(starts)
    return total_before[end + 1] - total_before[:-1]


def episode_returns(rewards, episode_starts):
    """Undiscounted return of each episode.

    Returns
    -------
    ndarray of float64, shape (n_episodes,)
    """
    rewards, starts = _check_stream(rewards, episode_starts)
    return np.bincount(episode_ids(starts), weights=rewards, minlength=int(starts.sum()))


def return_weights(returns, p):
    """Sample weights ``w = Rtilde ** p`` with ``Rtilde`` min-max scaled over the dataset.

    Parameters
    ----------
    returns : array of float, shape (n_samples,)
        Per-sample (discounted) returns ``R_n``.
    p : float >= 0
        Power; ``p = 0`` gives all-ones weights (behaviour cloning).

    Returns
    -------
    ndarray of float64, shape (n_samples,), values in [0, 1]. If every return
    is the same, all weights are 1.
    """
    returns = np.asarray(returns, dtype=np.float64)
    if p < 0:
        raise InvalidInputError(f"p must be >= 0 (got {p}); p = 0 is behaviour cloning")
    if returns.size == 0:
        return returns.copy()
    if not np.isfinite(returns).all():
        raise InvalidInputError("returns contain NaN or inf")
    low, high = returns.min(), returns.max()
    if high == low:
        return np.ones_like(returns)
    return ((returns - low) / (high - low)) ** p


def delay_rewards(rewards, episode_starts):
    """Move each episode's total reward onto its last step (zeros elsewhere).

    Returns
    -------
    ndarray of float64, shape (n_steps,)
    """
    rewards, starts = _check_stream(rewards, episode_starts)
    delayed = np.zeros_like(rewards)
    if rewards.size == 0:
        return delayed
    last_steps = np.append(np.flatnonzero(starts)[1:] - 1, rewards.size - 1)
    delayed[last_steps] = episode_returns(rewards, starts)
    return delayed
