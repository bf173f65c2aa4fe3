"""Franka Kitchen: the flat env, gravity feed-forward, the scripted subtask controllers and their datasets."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

from dtp_course import OfflineDataset
from dtp_course.recipes import recipes
from dtp_course.store import load_dataset
from dtp_course.demonstrators import kitchen
from dtp_course.errors import InvalidInputError

# FrankaKitchen-v1 adds uniform noise of robot_noise_ratio (0.01) x pos_noise_amp (at most 0.1) to each observed
# position, so an observed position is within this of the true one (rad or m).
OBSERVATION_NOISE = 0.01 * 0.1


def test_flat_observation_is_the_30_joint_positions_in_qpos_order():
    env = kitchen.make_env()
    model_qpos = env.unwrapped.data.qpos
    distinct = 0.01 * np.arange(1, 31)  # 10 x the noise apart: a swap of any two entries shows
    env.unwrapped.robot_env.init_qpos = distinct.copy()  # where reset puts the model (robot 9, objects 21)
    observation, _ = env.reset(seed=0)
    np.testing.assert_array_equal(model_qpos, distinct)
    assert observation.shape == (30,)
    np.testing.assert_allclose(observation, distinct, atol=OBSERVATION_NOISE)
    rng = np.random.default_rng(0)
    for _ in range(5):  # and it follows the model as the arm moves
        observation, *_ = env.step(rng.uniform(-1.0, 1.0, 9))
    np.testing.assert_allclose(observation, model_qpos, atol=OBSERVATION_NOISE)
    assert np.abs(model_qpos[:7] - distinct[:7]).max() > 0.05


def test_velocity_action_round_trips_to_the_servo_target_plus_gravity_over_kp():
    """a = (q_target + g / kp - q) / (2 dt): the env's servo target q + 2 a dt is then q_target + g / kp."""
    kin = kitchen.KitchenKinematics()
    env = gym.make(kitchen.ENV_ID)
    observation, _ = env.reset(seed=0)
    targets = np.r_[observation[:7] + [0.05, 0.08, 0.1, 0.06, -0.1, 0.12, -0.07], 0.02, 0.02]  # rad, m (fingers)
    action = kin.to_action(observation, targets)
    assert np.abs(action).max() < 1.0  # nothing clipped: a pure round trip
    env.step(action)
    feed_forward = kin.gravity(kitchen.object_qpos(observation)) / kin.kp
    assert np.abs(feed_forward).max() > 0.01  # rad: the term is there to see (joint 3 sags by 0.026 rad)
    np.testing.assert_allclose(env.unwrapped.data.ctrl[:9], targets + feed_forward, rtol=0, atol=1e-12)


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
    demonstrator.start_episode(np.random.default_rng(3))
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
    replay.start_episode(np.random.default_rng(0))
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


def test_v0_task_orders_are_the_ones_the_v0_datasets_were_made_with():
    """The first orders each v0 kind draws from seed 0, recorded when the v1 sets were added: a change to the
    draws would silently change the v0 datasets."""
    rng = np.random.default_rng(0)
    drawn = {kind: [kitchen.task_orders(kind, rng) for _ in range(3)] for kind in ("complete", "partial", "mixed")}
    assert drawn == GOLDEN_V0_ORDERS


def test_mixed_v1_uses_d4rls_mixed_targets_in_the_kitchens_order_and_shuffled_the_same_draws():
    """D4RL registers kitchen-mixed-v0 on microwave, kettle, bottom burner, light switch; v1 does too."""
    targets = set(kitchen.MIXED_TARGET_TASKS)
    assert targets == {"microwave", "kettle", "bottom burner", "light switch"}
    ordered = [kitchen.task_orders("mixed", np.random.default_rng(seed), version=1) for seed in range(200)]
    shuffled = [kitchen.task_orders("mixed-shuffled", np.random.default_rng(seed), version=1) for seed in range(200)]
    for one, other in zip(ordered, shuffled):
        assert sorted(one) == sorted(other) and len(one) == 4       # the same draw, only the order differs
        assert sum(task in targets for task in one) == 3            # never the whole target set
        assert one == sorted(one, key=kitchen.ALL_TASKS.index)      # the kitchen's fixed order
    assert any(one != other for one, other in zip(ordered, shuffled))
    assert {task for order in ordered for task in order} == set(kitchen.ALL_TASKS)
    assert {order[0] for order in ordered} == {"microwave", "kettle"}   # one of them is always drawn, and first
    assert len({order[0] for order in shuffled}) >= 6
    with pytest.raises(InvalidInputError, match="mixed-v1"):
        kitchen.task_orders("partial", np.random.default_rng(0), version=1)


def test_mixed_400_extends_mixed_v1_and_complete_v1_keeps_a_tail_after_the_last_target(monkeypatch):
    """mixed-400-v1 draws like mixed-v1 from its seed, so its first episodes are mixed-v1's; complete-v1's
    episodes go on after the fourth target, so its smallest return-to-go is 0 (complete-v0's is 1)."""
    from dtp_course.returns import returns_to_go

    recipe, larger = recipes()["dtp/kitchen/mixed-v1"], recipes()["dtp/kitchen/mixed-400-v1"]
    assert larger.seed == recipe.seed and larger.env_id == recipe.env_id
    monkeypatch.setitem(kitchen.KINDS, (1, "mixed"), ((1, 1),) + kitchen.KINDS[1, "mixed"][1:])
    monkeypatch.setitem(kitchen.KINDS, (1, "mixed-400"), ((2, 2),) + kitchen.KINDS[1, "mixed-400"][1:])
    first = kitchen.make_episodes("mixed", recipe.seed, progress=False, version=1)
    extended = kitchen.make_episodes("mixed-400", recipe.seed, progress=False, version=1)
    assert len(first) == 1 and len(extended) == 2
    for key in ("observations", "actions", "rewards"):
        assert np.array_equal(getattr(first[0], key), getattr(extended[0], key)), key
    rng = np.random.default_rng(3)
    assert kitchen.task_orders("mixed-400", rng, version=1) == kitchen.task_orders("mixed", np.random.default_rng(3), version=1)
    for version, smallest in ((0, 1.0), (1, 0.0)):
        data = load_dataset(f"dtp/kitchen/complete-v{version}", progress=False)
        assert set(data.episode_returns()) == {4.0}
        assert returns_to_go(data.rewards, data.episode_starts).min() == smallest


def test_mixed_v1_env_rewards_d4rls_mixed_targets_and_not_the_slide_cabinet():
    for dataset_id, env_id in (("dtp/kitchen/mixed-v1", kitchen.MIXED_ENV_ID),
                               ("dtp/kitchen/mixed-shuffled-v1", kitchen.MIXED_ENV_ID),
                               ("dtp/kitchen/mixed-v0", kitchen.ENV_ID)):
        assert recipes()[dataset_id].env_id == env_id
    env = gym.make(kitchen.MIXED_ENV_ID)
    assert set(env.unwrapped.tasks_to_complete) == set(kitchen.MIXED_TARGET_TASKS)
    env.close()


def test_target_chain_completes_the_four_targets_and_its_return_is_the_reference_maximum():
    """The default chain on seed 0: each target task rewarded once, when it completes; the episode then ends.

    The recipes' reference scores (0 and 4, D4RL's normalisation) are the returns of doing nothing and of this run.
    """
    env = gym.make(kitchen.ENV_ID)
    demonstrator = kitchen.KitchenDemonstrator()
    demonstrator.start_episode(np.random.default_rng(0))
    observation, _ = env.reset(seed=0)
    rewards, completed_at, terminated, truncated = [], {}, False, False
    while not (terminated or truncated):
        observation, reward, terminated, truncated, _ = env.step(demonstrator(observation))
        rewards.append(reward)
        for task in kitchen.completed_tasks(observation, kitchen.ALL_TASKS):
            completed_at.setdefault(task, len(rewards))
    assert terminated and not truncated and len(rewards) < 300
    assert sorted(completed_at, key=completed_at.get) == list(kitchen.TARGET_TASKS)  # in D4RL's order, nothing else
    assert list(np.flatnonzero(rewards) + 1) == [completed_at[task] for task in kitchen.TARGET_TASKS]
    for kind in ("complete", "partial", "mixed"):
        recipe = recipes()[f"dtp/kitchen/{kind}-v0"]
        assert recipe.env_id == env.spec.id  # the env the data come from and the scores are measured in
        assert recipe.references == (0.0, sum(rewards))


def test_a_task_outside_the_target_set_is_done_but_not_rewarded():
    env = gym.make(kitchen.ENV_ID)
    demonstrator = kitchen.KitchenDemonstrator(["bottom burner"])
    demonstrator.start_episode(np.random.default_rng(3))
    observation, _ = env.reset(seed=3)
    total = 0.0
    for _ in range(60):
        observation, reward, *_ = env.step(demonstrator(observation))
        total += reward
    assert kitchen.completed_tasks(observation) == ["bottom burner"] and total == 0.0


def _fewer_episodes(monkeypatch, version, kind, full_quick):
    _, env_id, targets = kitchen.KINDS[version, kind]
    monkeypatch.setitem(kitchen.KINDS, (version, kind), (full_quick, env_id, targets))


def test_quick_datasets_complete_has_only_full_demos_and_mixed_none(store, monkeypatch):
    _fewer_episodes(monkeypatch, 0, "complete", (20, 1))
    _fewer_episodes(monkeypatch, 0, "mixed", (60, 2))
    complete = load_dataset("dtp/kitchen/complete-v0", progress=False)
    mixed = load_dataset("dtp/kitchen/mixed-v0", progress=False)
    assert complete.observations.shape[1] == 30 and complete.actions.shape[1] == 9
    assert (complete.ref_min_score, complete.ref_max_score) == (0.0, 4.0)
    assert np.all(complete.episode_returns() == 4) and complete.terminations.sum() == complete.n_episodes
    assert mixed.n_episodes == 2 and np.all(mixed.episode_returns() < 4)
    assert np.all(complete.normalized_score(complete.episode_returns()) == 100.0)


def _four_task_episode(steps_per_task=25, tail=5):
    """One kitchen-like episode: 4 tasks in turn, a reward as each ends, ``tail`` steps after (return-to-go 0).

    The observation (1-D) says which task is on; each task has its own action (shape (1,)).
    """
    task = np.repeat(np.arange(4), steps_per_task)
    observations = np.r_[task + np.tile(np.linspace(0.0, 0.9, steps_per_task), 4), np.full(tail, 4.5)]
    actions = np.r_[np.array([0.8, -0.6, 0.4, -0.9])[task], np.zeros(tail)]
    rewards = np.zeros(len(observations))
    rewards[np.arange(1, 5) * steps_per_task - 1] = 1.0
    starts = np.zeros(len(observations), bool)
    starts[0] = True
    dataset = OfflineDataset.from_arrays(
        observations[:, None].astype(np.float32), actions[:, None].astype(np.float32), rewards, starts,
        spaces.Box(-1.0, 1.0, (1,), np.float32), env_id=kitchen.ENV_ID, dataset_id="test/four-tasks-v0",
        observation_names=["task progress"])
    last_task = task == 3
    return dataset, observations[:len(task)][last_task][:, None].astype(np.float32), actions[:len(task)][last_task]


def _grid_policy(cell):
    """The tree policy a grid cell fits (one XGBoost thread: the same trees, without thread contention)."""
    from dtp_course import RCDTP, RWDTP
    from dtp_course.experiments.grid import cell_settings

    Policy = RCDTP if cell["algorithm"] == "rcdtp" else RWDTP
    return Policy(**cell_settings({"dataset_id": "", **cell}), seed=cell["seed"], n_jobs=1, verbose=False)


def _kitchen_cell(algorithm):
    from dtp_course import experiments

    return next(c for c in experiments.kitchen_cells([0], kinds=("complete",)) if c["algorithm"] == algorithm)


def test_kitchen_grid_rwdtp_fits_the_last_tasks_steps_where_the_locomotion_p_would_not():
    """With one reward per task the last task's steps have a quarter of the first's return: p = 4 weighs them
    (1/4)^4 = 1/256, too little for XGBoost's min_child_weight, p = 1 (the kitchen grid's) a quarter."""
    dataset, last_observations, last_actions = _four_task_episode()
    errors = {}
    for name, cell in [("kitchen grid", _kitchen_cell("rwdtp")), ("locomotion p", {"algorithm": "rwdtp", "seed": 0})]:
        policy = _grid_policy(cell).fit(dataset)
        errors[name] = np.abs(policy.predict(last_observations)[:, 0] - last_actions).mean()
    assert errors["kitchen grid"] < 0.1 and errors["locomotion p"] > 0.5, errors


def test_kitchen_grid_rcdtp_grows_the_papers_1000_trees_of_depth_6():
    rng = np.random.default_rng(0)
    n = 60  # noise to fit: the trees split as deep as they may
    dataset = OfflineDataset.from_arrays(
        rng.normal(size=(n, 2)).astype(np.float32), rng.uniform(-1, 1, (n, 1)).astype(np.float32),
        rng.integers(0, 2, n).astype(float), np.arange(n) % 20 == 0, spaces.Box(-1.0, 1.0, (1,), np.float32),
        env_id=kitchen.ENV_ID, dataset_id="test/noise-v0", observation_names=["a", "b"])
    policy = _grid_policy(_kitchen_cell("rcdtp")).fit(dataset)
    trees = policy.model_.get_booster().get_dump()  # one text per tree, a node's line indented by its depth
    leaf_depths = [len(line) - len(line.lstrip("\t"))
                   for tree in trees for line in tree.splitlines() if "leaf=" in line]
    assert len(trees) == 1000
    assert max(leaf_depths) == 6  # the deepest leaf: the trees grow to the depth they are allowed, no deeper


# tests/test_kitchen.py::test_v0_task_orders_are_the_ones_the_v0_datasets_were_made_with (from the code at 9a0940e)
GOLDEN_V0_ORDERS = {'complete': [['microwave', 'kettle', 'light switch', 'slide cabinet'], ['microwave', 'kettle', 'light switch', 'slide cabinet'], ['microwave', 'kettle', 'light switch', 'slide cabinet']], 'partial': [['microwave', 'light switch', 'slide cabinet', 'bottom burner'], ['microwave', 'kettle', 'light switch', 'slide cabinet'], ['microwave', 'kettle', 'slide cabinet', 'top burner']], 'mixed': [['bottom burner', 'slide cabinet', 'microwave', 'light switch'], ['hinge cabinet', 'slide cabinet', 'kettle', 'light switch'], ['kettle', 'bottom burner', 'slide cabinet', 'microwave']]}
