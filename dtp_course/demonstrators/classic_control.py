"""Scripted CartPole and Pendulum experts, and the noise that makes them "medium".

The medium datasets mirror d3rlpy's classic-control data in spirit: a
demonstrator of middling skill. Here that is an expert controller with a
noise level drawn per episode: CartPole hands a fraction ``eps`` of its steps
to a random push (:class:`EpsilonMixture`), Pendulum adds Gaussian torque
noise of std ``sigma`` (:class:`GaussianNoise`). Episodes therefore range
from near-expert to near-random, which is the mix return weighting is meant
to sort out.
"""

import numpy as np
from gymnasium import spaces

# CartPole-v1 observation: cart position (m), cart velocity (m/s),
# pole angle (rad), pole angular velocity (rad/s). Action 1 pushes right.
CARTPOLE_GAINS = np.array([0.1, 0.5, 10.0, 1.5])

# Pendulum-v1: theta = 0 is upright; theta'' = 15 sin(theta) + 3 u, |u| <= 2.
PENDULUM_TOP_ENERGY = 15.0  # 0.5 theta'^2 + 15 cos(theta) at rest, upright


def cartpole_expert(observation):
    """Linear state feedback: push right when the pole leans or falls right.

    Parameters
    ----------
    observation : ndarray of shape (4,)

    Returns
    -------
    int, 0 (push left) or 1 (push right). Scores 500/500 on CartPole-v1.
    """
    return int(np.dot(CARTPOLE_GAINS, observation) > 0)


def pendulum_expert(observation):
    """Energy-pumping swing-up, then a PD controller near the top.

    Parameters
    ----------
    observation : ndarray of shape (3,)
        ``[cos(theta), sin(theta), theta_dot]``.

    Returns
    -------
    ndarray of shape (1,), torque in N m, clipped to [-2, 2]. Scores about
    -140 on Pendulum-v1 (100 episodes).
    """
    cos_theta, sin_theta, theta_dot = observation
    theta = np.arctan2(sin_theta, cos_theta)
    if cos_theta > 0.85:  # within ~30 degrees of upright: balance
        torque = -(10.0 * theta + 2.0 * theta_dot)
    else:  # pump energy towards the upright energy, in the direction of motion
        energy = 0.5 * theta_dot**2 + 15.0 * cos_theta
        direction = 1.0 if theta_dot >= 0 else -1.0
        torque = (PENDULUM_TOP_ENERGY - energy) * direction
    return np.array([np.clip(torque, -2.0, 2.0)], dtype=np.float32)


def random_action(action_space, rng):
    """A uniformly random action drawn from ``rng`` (not the space's own seed)."""
    if isinstance(action_space, spaces.Discrete):
        return int(action_space.start + rng.integers(action_space.n))
    if isinstance(action_space, spaces.Box):
        return rng.uniform(action_space.low, action_space.high).astype(action_space.dtype)
    raise TypeError(f"random actions for {type(action_space).__name__} spaces are not supported")


class RandomPolicy:
    """Uniformly random actions: the lower reference score of every dataset."""

    def __init__(self, action_space):
        self.action_space = action_space
        self.rng = np.random.default_rng(0)

    def start_episode(self, rng):
        self.rng = rng

    def __call__(self, observation):
        return random_action(self.action_space, self.rng)


class EpsilonMixture:
    """An expert that takes a random action with probability ``eps`` per step.

    ``eps`` is drawn once per episode, uniformly from ``eps_range``.
    """

    def __init__(self, expert, action_space, eps_range):
        self.expert = expert
        self.action_space = action_space
        self.eps_range = eps_range
        self.rng = np.random.default_rng(0)
        self.eps = eps_range[0]

    def start_episode(self, rng):
        self.rng = rng
        self.eps = rng.uniform(*self.eps_range)

    def __call__(self, observation):
        if self.rng.random() < self.eps:
            return random_action(self.action_space, self.rng)
        return self.expert(observation)


class GaussianNoise:
    """A continuous-action expert plus Gaussian noise of std ``sigma`` (clipped to the space).

    ``sigma`` is drawn once per episode, uniformly from ``sigma_range``.
    """

    def __init__(self, expert, action_space, sigma_range):
        self.expert = expert
        self.action_space = action_space
        self.sigma_range = sigma_range
        self.rng = np.random.default_rng(0)
        self.sigma = sigma_range[0]

    def start_episode(self, rng):
        self.rng = rng
        self.sigma = rng.uniform(*self.sigma_range)

    def __call__(self, observation):
        action = self.expert(observation) + self.sigma * self.rng.standard_normal(self.action_space.shape)
        return np.clip(action, self.action_space.low, self.action_space.high).astype(self.action_space.dtype)
