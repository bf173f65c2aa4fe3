"""Franka Kitchen: the flat env, gravity feed-forward, the scripted subtask controllers and their datasets."""

import gymnasium as gym
import numpy as np
import pytest

from dtp_course.catalog import RECIPES
from dtp_course.data import load_dataset
from dtp_course.demonstrators import kitchen


def test_env_observes_joint_positions_only_and_has_the_target_set():
    env = gym.make(kitchen.ENV_ID)
    observation, _ = env.reset(seed=0)
    assert observation.shape == (30,) and env.action_space.shape == (9,)
    assert set(env.unwrapped.tasks_to_complete) == set(kitchen.TARGET_TASKS)
    assert env.spec.max_episode_steps == kitchen.EPISODE_STEPS
    assert kitchen.completed_tasks(observation) == []


def test_gravity_feed_forward_holds_the_arm_where_zero_velocity_lets_it_sag():
    kin = kitchen.KitchenKinematics()
    drift = {}
    for compensate in (True, False):
        env = gym.make(kitchen.ENV_ID)
        observation, _ = env.reset(seed=0)
        start = observation[:9].copy()
        for _ in range(20):
            action = kin.to_action(observation, start) if compensate else np.zeros(9)
            observation, *_ = env.step(action)
        drift[compensate] = np.abs(observation[:7] - start[:7]).max()
    assert drift[True] < 0.02 < drift[False]  # rad: without it joint 3 sags by about 0.26 rad


def test_demonstrator_repeats_itself_under_a_seed(demonstrator_actions):
    runs = [demonstrator_actions(kitchen.KitchenDemonstrator(["microwave", "light switch"], action_noise=0.1),
                                 kitchen.ENV_ID, seed=7, steps=40) for _ in range(2)]
    np.testing.assert_array_equal(runs[0], runs[1])
    assert runs[0].shape == (40, 9) and np.abs(runs[0]).max() <= 1


@pytest.mark.parametrize("task, steps", [("light switch", 60), ("microwave", 80), ("top burner", 60),
                                         ("hinge cabinet", 90)])
def test_subtask_controller_completes_its_subtask_in_a_short_episode(task, steps):
    done, used, _ = kitchen.run_episode(kitchen.KitchenDemonstrator([task]), seed=3, max_steps=steps,
                                        tasks_to_complete=list(kitchen.ALL_TASKS))
    assert task in done, f"{task} not completed in {steps} steps (completed: {done})"


def test_microwave_controller_grips_again_after_the_handle_is_torn_out():
    """Open the fingers for a few steps mid-pull (the handle slips out); the controller must re-grip and finish."""
    demonstrator = kitchen.KitchenDemonstrator(["microwave"])
    demonstrator.reset(np.random.default_rng(3))
    env = gym.make(kitchen.ENV_ID, tasks_to_complete=list(kitchen.ALL_TASKS))
    observation, _ = env.reset(seed=3)
    torn, done = 0, False
    for _ in range(250):
        action = demonstrator(observation)
        if demonstrator.phase == kitchen.PartPhase.DRIVE and observation[22] < -0.1 and torn < 6:  # door joint
            action[7:], torn = 1.0, torn + 1  # fingers wide open: the handle leaves the hand
        observation, *_ = env.step(action)
        done = "microwave" in kitchen.completed_tasks(observation)
        if done:
            break
    assert torn == 6 and demonstrator.restarts >= 1, "the slip was not seen"
    assert done, f"microwave not completed after the slip (door at {observation[22]:.2f} rad)"


def test_dart_episode_stores_the_clean_action_of_each_visited_state():
    env = gym.make(kitchen.ENV_ID)
    episode, _ = kitchen.record_episode(env, kitchen.KitchenDemonstrator(["light switch"]), seed=5, index=0,
                                        rng=np.random.default_rng(5))
    replay = kitchen.KitchenDemonstrator(["light switch"])
    replay.reset(np.random.default_rng(0))
    clean = np.array([replay(observation) for observation in episode.observations[:-1]])
    np.testing.assert_array_equal(clean, episode.actions)  # same state, same clean action
    again, _ = kitchen.record_episode(env, kitchen.KitchenDemonstrator(["light switch"]), seed=5, index=0,
                                      rng=np.random.default_rng(5))
    np.testing.assert_array_equal(again.observations, episode.observations)  # same seed, same episode
    executed = (episode.observations[1:, :9] - episode.observations[:-1, :9]) / (kitchen.VELOCITY_SCALE * kitchen.DT)
    assert np.abs(executed[:, :7] - episode.actions[:, :7]).mean() > 0.01  # the arm was pushed off its path


def test_unknown_subtask_names_the_known_ones():
    with pytest.raises(ValueError, match="choose from"):
        kitchen.KitchenDemonstrator(["dishes"])


def test_task_orders_follow_d4rl_definitions():
    rng = np.random.default_rng(0)
    target = list(kitchen.TARGET_TASKS)
    complete = [kitchen.task_orders("complete", rng) for _ in range(50)]
    partial = [kitchen.task_orders("partial", rng) for _ in range(200)]
    mixed = [kitchen.task_orders("mixed", rng) for _ in range(200)]
    assert all(order == target for order in complete)
    assert any(order == target for order in partial) and any(order != target for order in partial)
    assert not any(set(target) <= set(order) for order in mixed)
    assert all(len(order) == 4 for order in partial + mixed)
    others = [task for order in partial + mixed for task in order if task not in target]
    assert set(others) == set(kitchen.OTHER_TASKS)  # every working non-target controller shows up
    assert all(sum(task not in target for task in order) == 1 for order in mixed)


def test_kitchen_recipes_declare_the_d4rl_references():
    for kind in ("complete", "partial", "mixed"):
        recipe = RECIPES[f"dtp/kitchen/{kind}-v0"]
        assert recipe.references == (0.0, 4.0) and recipe.env_id == kitchen.ENV_ID


def test_quick_datasets_complete_has_only_full_demos_and_mixed_none(store, monkeypatch):
    monkeypatch.setitem(kitchen.KIND_EPISODES, "complete", (20, 1))
    monkeypatch.setitem(kitchen.KIND_EPISODES, "mixed", (60, 2))
    complete = load_dataset("dtp/kitchen/complete-v0", progress=False)
    mixed = load_dataset("dtp/kitchen/mixed-v0", progress=False)
    assert complete.observations.shape[1] == 30 and complete.actions.shape[1] == 9
    assert (complete.ref_min_score, complete.ref_max_score) == (0.0, 4.0)
    assert np.all(complete.episode_returns() == 4) and complete.terminations.sum() == complete.n_episodes
    assert mixed.n_episodes == 2 and np.all(mixed.episode_returns() < 4)
    assert np.all(complete.normalized_score(complete.episode_returns()) == 100.0)


def test_kitchen_grid_fits_rwdtp_with_p_1_and_rcdtp_with_the_papers_settings():
    from dtp_course import reproduce

    cells = reproduce.kitchen_cells([0], kinds=("complete",))
    settings = {cell["algorithm"]: reproduce.policy_settings(cell["algorithm"], **reproduce._settings(cell))
                for cell in cells}
    assert settings["rwdtp"]["p"] == 1.0 and settings["rwdtp"]["n_estimators"] == 100
    assert settings["rcdtp"]["n_estimators"] == 1000 and settings["rcdtp"]["max_depth"] == 6
