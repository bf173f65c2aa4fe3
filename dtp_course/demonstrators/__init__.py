"""Demonstrators: the policies that make this course's offline datasets.

A demonstrator (:class:`dtp_course.protocols.Demonstrator`) is a callable
``action = demonstrator(observation)`` with a ``start_episode(rng)`` called at
the start of each episode. They live in the repo
(scripted here, trained weights under ``data/`` for the harder robots), so
every dataset can be regenerated bit for bit from its seed.
"""

from .classic_control import (
    GaussianNoise,
    EpsilonMixture,
    RandomPolicy,
    cartpole_expert,
    pendulum_expert,
)

__all__ = ["GaussianNoise", "EpsilonMixture", "RandomPolicy", "cartpole_expert", "pendulum_expert"]
