"""The datasets this project can make, each from a demonstrator in the repo.

A :class:`DatasetRecipe` says which env, which demonstrator, how many
episodes (full and quick mode) and which seed. ``make_dataset`` in
:mod:`dtp_course.data` turns a recipe into a Minari dataset; the reference
scores (random policy, expert demonstrator) are measured, not typed in.
"""

from dataclasses import dataclass, field
from typing import Callable

from .demonstrators import EpsilonMixture, GaussianNoise, cartpole_expert, pendulum_expert

REFERENCE_EPISODES = 100  # episodes averaged for ref_min_score / ref_max_score


@dataclass(frozen=True)
class DatasetRecipe:
    """How to make one dataset.

    Attributes
    ----------
    dataset_id : str
        Minari id, ``namespace/name-v0``.
    env_id : str
        Gymnasium id the demonstrator runs in.
    expert : callable
        ``action = expert(observation)``; gives ``ref_max_score``.
    make_behaviour : callable
        ``make_behaviour(action_space) -> demonstrator`` that generates the data.
    n_episodes, quick_episodes : int
        Episodes in full and quick mode.
    seed : int
        Seed of the data episodes (references use other seeds).
    description : str
        One paragraph for the dataset card and Minari metadata.
    observation_names : tuple of str
        Names of the observation entries, in order (the env's documentation).
    """

    dataset_id: str
    env_id: str
    expert: Callable
    make_behaviour: Callable
    n_episodes: int
    quick_episodes: int
    seed: int
    description: str
    observation_names: tuple = field(default=())


CARTPOLE_MEDIUM = DatasetRecipe(
    dataset_id="dtp/cartpole/medium-v0",
    env_id="CartPole-v1",
    expert=cartpole_expert,
    make_behaviour=lambda space: EpsilonMixture(cartpole_expert, space, eps_range=(0.35, 0.75)),
    n_episodes=500,
    quick_episodes=60,
    seed=1000,
    description=(
        "CartPole-v1, medium: a linear state-feedback expert (500/500) that takes a uniformly "
        "random action with probability eps per step, eps ~ U(0.35, 0.75) drawn per episode."
    ),
    observation_names=("cart position", "cart velocity", "pole angle", "pole angular velocity"),
)

PENDULUM_MEDIUM = DatasetRecipe(
    dataset_id="dtp/pendulum/medium-v0",
    env_id="Pendulum-v1",
    expert=pendulum_expert,
    make_behaviour=lambda space: GaussianNoise(pendulum_expert, space, sigma_range=(0.5, 4.0)),
    n_episodes=500,
    quick_episodes=60,
    seed=2000,
    description=(
        "Pendulum-v1, medium: an energy-pumping swing-up with PD balancing (about -145) whose "
        "torque gets Gaussian noise of std sigma (clipped to [-2, 2]), sigma ~ U(0.5, 4.0) N m "
        "drawn per episode."
    ),
    observation_names=("cos(theta)", "sin(theta)", "angular velocity"),
)

RECIPES = {recipe.dataset_id: recipe for recipe in (CARTPOLE_MEDIUM, PENDULUM_MEDIUM)}
