"""The datasets this project can make, each from a demonstrator in the repo.

A :class:`DatasetRecipe` says which env, which demonstrator, how many
episodes (full and quick mode) and which seed. :mod:`dtp_course.store` (the
only module that reads recipes) turns one into a Minari dataset; the
reference scores (random policy, expert demonstrator) are measured, not typed in.

Recipes hold *factories*: nothing is built when this module is read, and
:func:`recipes` imports the demonstrator modules only when first called
(the store calls it when it makes or lists datasets).
"""

import functools
from dataclasses import dataclass, field
from functools import partial
from itertools import product
from typing import Callable, Optional

import numpy as np

REFERENCE_EPISODES = 100  # episodes averaged for ref_min_score / ref_max_score
ADROIT_NOISE = 0.02  # std of the Gaussian action noise in the Adroit data (actions in [-1, 1]); 0.04 already halves relocate success


@dataclass(frozen=True)
class DatasetRecipe:
    """How to make one dataset.

    Attributes
    ----------
    dataset_id : str
        Minari id, ``namespace/name-v0``.
    env_id : str
        Gymnasium id the demonstrator runs in.
    make_expert : callable
        ``make_expert() -> demonstrator`` whose return is ``ref_max_score``.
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
    build : callable, optional
        ``build(seed, progress) -> list of EpisodeBuffer`` for data that is not
        "n episodes of one behaviour" (the locomotion sets); replaces
        ``make_behaviour`` and the episode counts.
    concatenate : tuple of str, optional
        Ids of datasets whose episodes, in that order, make this one (medium-expert);
        the store makes them first.
    reference_episodes : (int, int)
        Episodes behind each reference score, full and quick mode.
    reference_seed : int, optional
        Seed of the reference episodes (default ``seed + 1_000_000``).
    references : (float, float), optional
        Fixed ``(ref_min_score, ref_max_score)`` instead of measured ones (kitchen: 0 and 4 tasks, as D4RL).
    requires : tuple of Path
        Committed files the recipe is made from (the SAC exports); :meth:`missing` names those not there.
    """

    dataset_id: str
    env_id: str
    make_expert: Callable
    seed: int
    description: str
    make_behaviour: Optional[Callable] = None
    n_episodes: int = 0
    quick_episodes: int = 0
    observation_names: tuple = field(default=())
    build: Optional[Callable] = None
    concatenate: tuple = ()
    reference_episodes: tuple = (REFERENCE_EPISODES, REFERENCE_EPISODES)
    reference_seed: Optional[int] = None
    references: Optional[tuple] = None
    requires: tuple = ()

    def missing(self):
        """The required files that do not exist (empty when the recipe can be made)."""
        return [path for path in self.requires if not path.exists()]


@functools.cache
def recipes():
    """Every dataset this project can make: ``{dataset_id: DatasetRecipe}`` (built on first call)."""
    from .demonstrators import EpsilonMixture, GaussianNoise, cartpole_expert, pendulum_expert
    from .demonstrators import adroit, kitchen, locomotion, maze2d
    from .demonstrators.drone import DetunedHoverPD, HoverPD
    from .demonstrators.racecar import GapPursuit
    from .envs import HOVER_GOAL_ID, RACECAR_ID

    CARTPOLE_MEDIUM = DatasetRecipe(
        dataset_id="dtp/cartpole/medium-v0",
        env_id="CartPole-v1",
        make_expert=lambda: cartpole_expert,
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
        make_expert=lambda: pendulum_expert,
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

    # Observation layouts from the gymnasium MuJoCo docs (v5, x position excluded).
    _HOPPER_NAMES = ("torso z", "torso angle", "thigh angle", "leg angle", "foot angle", "torso x velocity",
                     "torso z velocity", "torso angular velocity", "thigh angular velocity", "leg angular velocity",
                     "foot angular velocity")
    _WALKER_NAMES = ("torso z", "torso angle", "right thigh angle", "right leg angle", "right foot angle",
                     "left thigh angle", "left leg angle", "left foot angle", "torso x velocity", "torso z velocity",
                     "torso angular velocity", "right thigh angular velocity", "right leg angular velocity",
                     "right foot angular velocity", "left thigh angular velocity", "left leg angular velocity",
                     "left foot angular velocity")
    _CHEETAH_NAMES = ("tip z", "tip angle", "back thigh angle", "back shin angle", "back foot angle",
                      "front thigh angle", "front shin angle", "front foot angle", "tip x velocity", "tip z velocity",
                      "tip angular velocity", "back thigh angular velocity", "back shin angular velocity",
                      "back foot angular velocity", "front thigh angular velocity", "front shin angular velocity",
                      "front foot angular velocity")
    _LOCOMOTION_KINDS = {
        "medium": "1M steps of the medium ARS policy (first checkpoint at >= 40% of the expert's return) "
                  "with Gaussian action noise.",
        "medium-replay": "every training rollout of the ARS run before the medium checkpoint, replayed exactly.",
        "medium-expert": "the medium dataset's episodes followed by the expert dataset's.",
        "expert": "1M steps of the expert ARS policy (best evaluated checkpoint) with Gaussian action noise.",
    }


    def _robot_recipes(version, kinds, seed_base, make_expert, build, about, requires=lambda robot: ()):
        """The four datasets of each robot in one version: ``dtp/<robot>/<kind>-<version>``."""
        names = {"hopper": _HOPPER_NAMES, "halfcheetah": _CHEETAH_NAMES, "walker2d": _WALKER_NAMES}
        for robot_index, (robot, spec) in enumerate(locomotion.ROBOTS.items()):
            seed = seed_base * (robot_index + 3)
            for kind, what in kinds.items():
                yield DatasetRecipe(
                    dataset_id=f"dtp/{robot}/{kind}-{version}",
                    env_id=spec.env_id,
                    make_expert=make_expert(robot),
                    seed=seed,
                    description=f"{spec.env_id}, {kind}: {what} {about(robot)}",
                    observation_names=names[robot],
                    build=None if kind == "medium-expert" else build(robot, spec.env_id, kind),
                    concatenate=((f"dtp/{robot}/medium-{version}", f"dtp/{robot}/expert-{version}")
                                 if kind == "medium-expert" else ()),
                    reference_episodes=(REFERENCE_EPISODES, 5),
                    reference_seed=seed + 1_000_000,
                    requires=requires(robot),
                )

    def _locomotion_recipes():
        """Version 0: from the linear ARS policies (kept until every lesson reads version 1)."""
        return _robot_recipes(
            "v0", _LOCOMOTION_KINDS, 10_000,
            make_expert=lambda robot: partial(locomotion.Demonstrator, robot, "expert"),
            build=lambda robot, env_id, kind: partial(locomotion.make_episodes, robot, kind),
            about=lambda robot: (f"Linear policies trained here by ARS (data/demonstrators/{robot}-ars.json); "
                                 f"action noise std {locomotion.ACTION_NOISE[robot]}."))

    _SAC_KINDS = {
        "medium": "1M steps of the medium SAC actor (about a third of the expert's return; how it is chosen: "
                  "data/cards/locomotion.md), actions sampled from its Gaussian.",
        "medium-replay": "every transition the SAC run stored in its replay buffer before the medium actor, actions "
                         "as taken (uniform random for the first 10k steps).",
        "medium-expert": "the medium dataset's episodes followed by the expert dataset's.",
        "expert": "1M steps of the expert SAC actor (the best of the run's evaluated actors), actions sampled "
                  "from its Gaussian.",
    }

    def _sac_locomotion_recipes():
        """Version 1: D4RL's definitions, from the SAC runs (data/demonstrators/*-sac*)."""
        from .demonstrators import sac_datasets

        return _robot_recipes(
            "v1", _SAC_KINDS, 100_000,
            make_expert=lambda robot: partial(sac_datasets.SACActor, robot, "expert", sample=False),
            build=lambda robot, env_id, kind: partial(sac_datasets.make_episodes, robot, env_id, kind),
            about=lambda robot: (f"One SAC run trained here (data/demonstrators/{robot}-sac.json, "
                                 "data/cards/locomotion.md). Expert reference: the expert actor without sampling "
                                 "noise."),
            requires=sac_datasets.required_files)

    def _maze2d_recipes():
        # v2 is v1's stream (the same seed, the same steps) cut where the planner reached its targets, as D4RL's
        # generation script ends its episodes; v0 and v1 are cut into evaluation-length segments.
        for (version, steps, first_seed, cut), (maze_index, maze) in product(
                (("v0", maze2d.DATA_STEPS, 70_000, "fixed"), ("v1", maze2d.D4RL_STEPS, 80_000, "fixed"),
                 ("v2", maze2d.D4RL_STEPS, 80_000, "arrivals")), enumerate(maze2d.MAZES)):
            seed = first_seed + 1_000 * maze_index
            cut_text = (f"cut into {maze2d.EPISODE_STEPS[maze]}-step segments (the evaluation episode length)"
                        if cut == "fixed" else
                        f"cut where the planner reached its target, or after {maze2d.EPISODE_STEPS[maze]} steps "
                        "without (D4RL's generation script)")
            yield DatasetRecipe(
                dataset_id=f"dtp/maze2d/{maze}-{version}",
                env_id=maze2d.ENV_IDS[maze],
                make_expert=partial(maze2d.MazePlanner, maze),
                seed=seed,
                description=f"{maze2d.ENV_IDS[maze]} (PointMaze v3 {maze}, goal fixed in D4RL's goal cell "
                            f"{maze2d.GOAL_CELLS[maze]}, sparse reward): one continuing stream of a BFS + PD cell "
                            f"planner driving to random target cells with Gaussian action noise std "
                            f"{maze2d.ACTION_NOISE}, {cut_text}; {steps[maze]:,} steps in full mode"
                            + (" (D4RL's size)" if version != "v0" else "") + ". Observation (x, y, vx, vy), no goal.",
                observation_names=maze2d.OBSERVATION_NAMES,
                build=partial(maze2d.make_episodes, maze, steps=steps, cut=cut),
                reference_episodes=(50, 5),
                reference_seed=seed + 1_000_000,
            )


    RACECAR_TRAIN_TRACK = DatasetRecipe(
        dataset_id="dtp/racecar/train-track-v0",
        env_id=RACECAR_ID,
        make_expert=GapPursuit,
        make_behaviour=lambda space: GaussianNoise(GapPursuit(), space, sigma_range=(0.1, 0.7)),
        n_episodes=100,
        quick_episodes=10,
        seed=5000,
        description=(
            "dtp/Racecar-v0 on the training track (kidney), 500-step (25 s) episodes from random start points: "
            "a lidar pure-pursuit-towards-the-widest-gap controller whose [steering, motor] gets Gaussian noise "
            "of std sigma (clipped to [-1, 1]), sigma ~ U(0.1, 0.7) drawn per episode; wall contacts end episodes."
        ),
        observation_names=tuple(f"lidar {angle:+.0f} deg" for angle in np.linspace(-135, 135, 100)) + ("speed",),
        reference_episodes=(20, 3),
    )

    DRONE_HOVER = DatasetRecipe(
        dataset_id="dtp/drone/hover-v0",
        env_id=HOVER_GOAL_ID,
        make_expert=HoverPD,
        make_behaviour=lambda space: DetunedHoverPD(),
        n_episodes=100,
        quick_episodes=30,
        seed=6000,
        description=(
            "dtp/HoverGoal-v0 with z_target = 1 m (observation entry 2 is z_target - z), 240-step (8 s) episodes: "
            "a PD controller on z with gains drawn per episode, kp ~ U(0.3, 1.5) 1/m and kd ~ U(0, 0.8) s/m, "
            "plus Gaussian action noise of std 0.3 (the expert reference uses kp = 2.0, kd = 1.6)."
        ),
        observation_names=("x", "y", "z_target - z", "roll", "pitch", "yaw", "vx", "vy", "vz",
                           "roll rate", "pitch rate", "yaw rate") + tuple(f"action t-{k}" for k in range(15, 0, -1)),
        reference_episodes=(20, 5),
    )



    def _adroit_recipes():
        for task_index, (task, (env_id, steps, _)) in enumerate(adroit.TASKS.items()):
            demonstrator = adroit.DEMONSTRATORS[task]
            yield DatasetRecipe(
                dataset_id=f"dtp/{task}/expert-v0",
                env_id=env_id,
                make_expert=demonstrator,
                make_behaviour=lambda space, demonstrator=demonstrator: demonstrator(action_noise=ADROIT_NOISE),
                # 200k steps: 1000 episodes, pen 2000 (D4RL: 5000; about 2.5 min per task on a free core). Relocate's
                # RWDTP scored 56.6 ± 7.9 with 100 episodes, 89.4 ± 6.4 with 300, 102.0 ± 5.1 with 1000 (p = 0, K = 50,
                # 50 evaluation episodes; data/cards/adroit.md)
                n_episodes=200_000 // steps,
                quick_episodes=4,
                seed=100_000 + 10_000 * task_index,
                description=f"{env_id}, expert: {steps}-step episodes of the scripted {task} demonstrator "
                            f"(dtp_course/demonstrators/adroit.py: palm inverse kinematics and grasp primitives) "
                            f"with Gaussian action noise std {ADROIT_NOISE}. Not D4RL's data: no human "
                            f"demonstrations, no DAPG policy; see data/cards/adroit.md for its success rate.",
                reference_episodes=(50, 4),
            )
        yield _pen_sac_recipe()

    def _pen_sac_recipe():
        """dtp/pen/expert-v1: the pen's SAC actor (the scripted pen controller only holds the pen)."""
        from .demonstrators import sac_datasets
        from .envs.adroit import PEN_ENV_ID

        return DatasetRecipe(
            dataset_id="dtp/pen/expert-v1",
            env_id=PEN_ENV_ID,
            make_expert=partial(sac_datasets.SACActor, "pen", "expert", sample=False),
            make_behaviour=lambda space: sac_datasets.SACActor("pen", "expert"),
            n_episodes=2000,        # 200k steps, as the other Adroit sets (D4RL: 5000 episodes)
            quick_episodes=4,
            seed=140_000,
            description=f"{PEN_ENV_ID}, expert: 100-step episodes of a SAC actor trained here "
                        "(data/demonstrators/pen-sac.json: chosen by its success rate, which the card gives), "
                        "actions sampled from its Gaussian as SAC acts. Expert reference: the same actor without "
                        "sampling noise. Not D4RL's data: no human demonstrations, no DAPG policy; see "
                        "data/cards/adroit.md.",
            reference_episodes=(50, 4),
            requires=sac_datasets.required_files("pen"),
        )


    _KITCHEN_KINDS = {
        "complete": "every demonstration does the four target tasks in D4RL's order (microwave, kettle, light switch, "
                    "slide cabinet) and finishes all four (failed rollouts are dropped)",
        "partial": "half the demonstrations do the four target tasks in order, the others three of them plus one of "
                   "the bottom burner, top burner and hinge cabinet; some solve the target set, some do not",
        "mixed": "every demonstration does three target tasks and one of the bottom burner, top burner and hinge "
                 "cabinet in a random order; none solves the whole target set",
    }


    _KITCHEN_KINDS_V1 = {
        "complete": "as dtp/kitchen/complete-v0, recorded in an env that does not stop at the fourth target, so "
                    "every demonstration keeps its steps after it until the controller has finished, about 30 (return-to-go "
                    "0; in complete-v0 the smallest return-to-go is 1 and RWDTP gives the slide cabinet's steps weight 0)",
        "mixed": "every demonstration does three of D4RL's mixed target tasks (microwave, kettle, bottom burner, "
                 "light switch) and one of the top burner, slide cabinet and hinge cabinet, in the kitchen's fixed "
                 "order (microwave, kettle, bottom burner, top burner, light switch, slide cabinet, hinge cabinet); "
                 "none solves the whole target set",
        "mixed-shuffled": "as dtp/kitchen/mixed-v1, but each demonstration does its four subtasks in a random order",
        "mixed-400": "as dtp/kitchen/mixed-v1 with 400 demonstrations (about D4RL's 137k steps) instead of 100, "
                     "from the same seed: its first 100 episodes are mixed-v1's",
    }
    # One seed per set; mixed-400-v1 shares mixed-v1's, so that it extends it.
    _KITCHEN_SEEDS = {(0, "complete"): 200_000, (0, "partial"): 210_000, (0, "mixed"): 220_000,
                      (1, "mixed"): 230_000, (1, "mixed-shuffled"): 240_000, (1, "complete"): 250_000,
                      (1, "mixed-400"): 230_000}

    def _kitchen_recipes():
        kinds = [(0, kind, what) for kind, what in _KITCHEN_KINDS.items()] + [
            (1, kind, what) for kind, what in _KITCHEN_KINDS_V1.items()]
        for version, kind, what in kinds:
            seed = _KITCHEN_SEEDS[version, kind]
            (full, quick), env_id, targets = kitchen.KINDS[version, kind]
            yield DatasetRecipe(
                dataset_id=f"dtp/kitchen/{kind}-v{version}",
                env_id=env_id,
                make_expert=kitchen.KitchenDemonstrator,
                seed=seed,
                description=f"{env_id} (FrankaKitchen-v1 with tasks_to_complete = {', '.join(targets)}; "
                            f"observation: the 30 joint positions, robot 9 and objects 21, no velocities; {kitchen.EPISODE_STEPS} steps), {kind}: "
                            f"{what}. Scripted controllers (dtp_course/demonstrators/kitchen.py: DLS inverse kinematics, "
                            f"gravity feed-forward, phase machines), recorded DART-style: the arm runs with AR(1) action "
                            f"perturbations (std U{kitchen.PERTURBATION_STD} per episode, correlation "
                            f"{kitchen.PERTURBATION_CORRELATION}) and the data hold the clean corrective action; "
                            f"{full} episodes (quick mode {quick}), each ending 5 steps after its last subtask or where the env "
                            "terminates on the last target. Reward: the "
                            "env's, one per completed target task. References 0 and 4 tasks (D4RL). Not D4RL's human "
                            "teleoperation data; see data/cards/kitchen.md.",
                observation_names=kitchen.OBSERVATION_NAMES,
                build=partial(kitchen.make_episodes, kind, version=version),
                references=(0.0, 4.0),
            )

    return {recipe.dataset_id: recipe
            for recipe in (CARTPOLE_MEDIUM, PENDULUM_MEDIUM, *_locomotion_recipes(), *_sac_locomotion_recipes(),
                           *_adroit_recipes(),
                           *_maze2d_recipes(), RACECAR_TRAIN_TRACK, DRONE_HOVER, *_kitchen_recipes())}
