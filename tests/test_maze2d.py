"""Maze2d: the planner, the continuing stream, its cut into episodes, and top-x% selection."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

from dtp_course import OfflineDataset
from dtp_course.dataset import top_episodes
from dtp_course.demonstrators import maze2d
from dtp_course.errors import InvalidInputError


@pytest.mark.parametrize("maze", maze2d.MAZES)
def test_planner_reaches_the_goal_in_every_maze(maze):
    success, mean_return = maze2d.success_rate(maze, episodes=4, seed=123)
    assert success == 1.0
    assert mean_return > 0.3 * maze2d.EPISODE_STEPS[maze]  # and stays there for a good part of the episode


def test_noisy_planner_still_reaches_random_targets():
    stream = maze2d.run_stream("medium", 3000, seed=5, progress=False)
    assert stream["goals_reached"] >= 15  # the noise-free planner needs ~60 steps per target here


def test_env_has_flat_observation_fixed_goal_and_d4rl_length():
    env = gym.make(maze2d.ENV_IDS["large"])
    observation, _ = env.reset(seed=0)
    assert observation.shape == (4,) and env.observation_space.shape == (4,)
    assert env.spec.max_episode_steps == 800
    goal = env.unwrapped.goal
    assert np.all(np.abs(goal - maze2d.cell_centre("large", maze2d.GOAL_CELLS["large"])) <= 0.25)


def test_bfs_path_leads_to_the_target():
    steps = maze2d.next_cells("large", maze2d.GOAL_CELLS["large"])
    cell, hops = (1, 1), 0
    while cell != maze2d.GOAL_CELLS["large"]:
        cell, hops = steps[cell], hops + 1
    assert hops == 14  # counted by hand: down 2, right 5, down 2, right 2, down 2, right 1
    assert len(steps) == len(maze2d.free_cells("large"))


def test_stream_is_deterministic_under_a_seed():
    first = maze2d.run_stream("umaze", 400, seed=7, progress=False)
    second = maze2d.run_stream("umaze", 400, seed=7, progress=False)
    other = maze2d.run_stream("umaze", 400, seed=8, progress=False)
    for key in ("observations", "actions", "rewards"):
        np.testing.assert_array_equal(first[key], second[key])
    assert not np.array_equal(first["actions"], other["actions"])


def test_dataset_is_the_same_when_made_twice(store):
    from dtp_course.store import load_dataset, make_dataset

    first = load_dataset("dtp/maze2d/umaze-v0", progress=False)
    make_dataset("dtp/maze2d/umaze-v0", overwrite=True, progress=False)
    second = load_dataset("dtp/maze2d/umaze-v0", progress=False)
    np.testing.assert_array_equal(first.observations, second.observations)
    np.testing.assert_array_equal(first.actions, second.actions)
    assert first.ref_max_score == second.ref_max_score and first.ref_max_score > first.ref_min_score
    assert first.observation_names == maze2d.OBSERVATION_NAMES


def test_stream_is_cut_into_evaluation_length_segments():
    stream = maze2d.run_stream("umaze", 700, seed=1, progress=False)
    episodes = maze2d.cut_stream(stream, 300)
    assert [len(e.rewards) for e in episodes] == [300, 300, 100]
    assert all(e.truncations[-1] and not e.terminations.any() for e in episodes)
    # Segments are consecutive pieces of one run: each begins where the last ended.
    for before, after in zip(episodes[:-1], episodes[1:]):
        np.testing.assert_array_equal(before.observations[-1], after.observations[0])
    np.testing.assert_array_equal(np.concatenate([e.rewards for e in episodes]), stream["rewards"])


def test_loaded_dataset_episodes_start_every_evaluation_length(store):
    from dtp_course.store import load_dataset

    dataset = load_dataset("dtp/maze2d/umaze-v0", progress=False)
    assert np.array_equal(np.flatnonzero(dataset.episode_starts), np.arange(0, len(dataset), 300))
    assert dataset.timesteps.max() == 299


def _dataset_with_returns(returns, length=3):
    n = len(returns) * length
    rewards = np.zeros(n)
    rewards[length - 1::length] = returns  # each episode's return on its last step
    starts = np.zeros(n, bool)
    starts[::length] = True
    observations = np.repeat(np.arange(len(returns), dtype=np.float32), length)[:, None]
    return OfflineDataset.from_arrays(observations, np.zeros((n, 1)), rewards, starts,
                                      spaces.Box(-1.0, 1.0, (1,), np.float32))


def test_top_episodes_keeps_the_best_whole_episodes_in_order():
    dataset = _dataset_with_returns([5.0, 1.0, 9.0, 3.0, 7.0, 0.0, 2.0, 8.0, 4.0, 6.0])
    top = top_episodes(dataset, 0.3)
    np.testing.assert_array_equal(top.episode_returns(), [9.0, 7.0, 8.0])  # episodes 2, 4, 7, original order
    np.testing.assert_array_equal(np.unique(top.observations), [2.0, 4.0, 7.0])
    assert len(top) == 9 and top.n_episodes == 3 and top.timesteps.max() == 2


def test_top_episodes_rounds_up_and_breaks_ties_by_order():
    dataset = _dataset_with_returns([0.0, 1.0, 1.0, 0.0, 1.0])
    np.testing.assert_array_equal(np.unique(top_episodes(dataset, 0.5).observations), [1.0, 2.0, 4.0])
    np.testing.assert_array_equal(np.unique(top_episodes(dataset, 0.1).observations), [1.0])
    assert len(top_episodes(dataset, 1.0)) == len(dataset)


@pytest.mark.parametrize("fraction", [0.0, -0.5, 1.5])
def test_top_episodes_rejects_fractions_outside_0_1(fraction):
    with pytest.raises(InvalidInputError, match="fraction must be in"):
        top_episodes(_dataset_with_returns([1.0, 2.0]), fraction)


def test_the_v1_mazes_have_d4rls_sizes_and_their_own_seeds():
    from dtp_course.recipes import recipes

    assert maze2d.D4RL_STEPS == {"umaze": 1_000_000, "medium": 2_000_000, "large": 4_000_000}
    for maze in maze2d.MAZES:
        v0, v1 = recipes()[f"dtp/maze2d/{maze}-v0"], recipes()[f"dtp/maze2d/{maze}-v1"]
        assert v0.build.keywords["steps"] is maze2d.DATA_STEPS and v1.build.keywords["steps"] is maze2d.D4RL_STEPS
        assert v0.seed != v1.seed and f"{maze2d.D4RL_STEPS[maze]:,} steps" in v1.description


def test_arrival_starts_cut_at_each_arrival_and_after_max_steps_without():
    arrivals = np.array([0, 0, 1, 0, 0, 0, 0, 1, 1, 0], bool)
    # step 0; the arrival at 2; 5 = three steps after 2 without one; the arrivals at 7 and 8
    np.testing.assert_array_equal(np.flatnonzero(maze2d.arrival_starts(arrivals, 3)), [0, 2, 5, 7, 8])


def test_stream_cut_at_arrivals_gives_one_target_per_episode():
    stream = maze2d.run_stream("umaze", 2000, seed=1, progress=False)
    episodes = maze2d.cut_stream(stream, 300, cut="arrivals")
    lengths = [len(e.rewards) for e in episodes]
    assert sum(lengths) == 2000 and max(lengths) <= 300 and len(episodes) > 2000 // 300
    starts = np.cumsum([0] + lengths[:-1])
    # every episode but the first starts where the planner took a new target, or 300 steps after the last start
    assert all(stream["arrivals"][s] or length_before == 300 for s, length_before in zip(starts[1:], lengths[:-1]))
    # within an episode the planner keeps one target
    for start, length in zip(starts, lengths):
        assert len({tuple(t) for t in stream["targets"][start:start + length]}) == 1
    np.testing.assert_array_equal(np.concatenate([e.rewards for e in episodes]), stream["rewards"])
    for before, after in zip(episodes[:-1], episodes[1:]):
        np.testing.assert_array_equal(before.observations[-1], after.observations[0])
    with pytest.raises(InvalidInputError, match="cut must be"):
        maze2d.cut_stream(stream, 300, cut="random")


def test_the_v2_mazes_are_the_v1_streams_cut_at_arrivals():
    from dtp_course.recipes import recipes

    for maze in maze2d.MAZES:
        v1, v2 = recipes()[f"dtp/maze2d/{maze}-v1"], recipes()[f"dtp/maze2d/{maze}-v2"]
        assert v2.seed == v1.seed and v2.build.keywords["steps"] is maze2d.D4RL_STEPS
        assert v1.build.keywords["cut"] == "fixed" and v2.build.keywords["cut"] == "arrivals"
        assert "D4RL's generation script" in v2.description
