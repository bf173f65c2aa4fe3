"""The pybullet envs (dtp/Racecar-v0, dtp/Hover-v0, dtp/HoverGoal-v0) and their demonstrators."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from dtp_course.demonstrators.drone import DetunedHoverPD, HoverPD
from dtp_course.demonstrators.racecar import GapPursuit
from dtp_course.envs import HOVER_GOAL_ID, HOVER_ID, RACECAR_ID
from dtp_course.envs.drone import HOVER_RPM, KF, MASS
from dtp_course.envs.tracks import TRACK_NAMES, make_track

pytest.importorskip("pybullet")


def _rollout(env, actions, seed):
    observation, _ = env.reset(seed=seed)
    observations, rewards = [observation], []
    for action in actions:
        observation, reward, terminated, truncated, _ = env.step(action)
        observations.append(observation)
        rewards.append(reward)
        if terminated or truncated:
            break
    return np.array(observations), np.array(rewards)


# -- gymnasium API ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("env_id, kwargs", [(RACECAR_ID, {}), (RACECAR_ID, {"track": "lshape"}),
                                            (HOVER_ID, {}), (HOVER_GOAL_ID, {"z_target": 0.6})])
def test_env_passes_gymnasium_check_env(env_id, kwargs):
    env = gym.make(env_id, **kwargs)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("env_id", [RACECAR_ID, HOVER_GOAL_ID])
def test_same_seed_same_episode_other_seed_other_start(env_id):
    actions = np.random.default_rng(0).uniform(-1, 1, (40, gym.spec(env_id).make().action_space.shape[0]))
    first, second, other = (gym.make(env_id) for _ in range(3))
    obs_a, rewards_a = _rollout(first, actions, seed=7)
    obs_b, rewards_b = _rollout(second, actions, seed=7)
    obs_c, _ = _rollout(other, actions, seed=8)
    np.testing.assert_array_equal(obs_a, obs_b)
    np.testing.assert_array_equal(rewards_a, rewards_b)
    assert not np.array_equal(obs_a[0], obs_c[0])


def test_registered_time_limits_match_the_method_sheet():
    assert gym.spec(RACECAR_ID).max_episode_steps == 500  # 25 s at 20 Hz
    assert gym.spec(HOVER_ID).max_episode_steps == 240  # 8 s at 30 Hz


# -- racecar ---------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", TRACK_NAMES)
def test_track_progress_inverts_pose_at_and_walls_are_one_mesh(name):
    track = make_track(name)
    for s in np.linspace(0, track.length, 7, endpoint=False):
        xy, _ = track.pose_at(s, lateral=0.4)
        error = (track.progress(xy) - s + track.length / 2) % track.length - track.length / 2
        assert abs(error) < 0.06
    vertices, indices = track.wall_mesh()
    assert vertices.shape == (4 * len(track.centreline), 3)
    assert len(indices) == 2 * 6 * len(track.centreline)  # two triangles per wall segment, two walls
    gap = np.linalg.norm(track.left_wall - track.right_wall, axis=1)
    np.testing.assert_allclose(gap, track.width)


def test_racecar_observation_is_lidar_in_metres_plus_speed():
    env = gym.make(RACECAR_ID)
    observation, _ = env.reset(seed=0)
    assert observation.shape == (101,)
    assert 0.0 < observation[:100].min() < 2.0  # a wall is within the 2 m track somewhere
    assert observation[:100].max() <= 10.0
    assert observation[100] == pytest.approx(0.0, abs=0.3)  # starts at rest


def test_racecar_reward_is_fraction_of_lap_gained_and_backwards_is_negative():
    env = gym.make(RACECAR_ID, track="oval")
    expert = GapPursuit()
    observation, info = env.reset(seed=3)
    start, total = info["arc_length"], 0.0
    for _ in range(60):
        observation, reward, terminated, _, info = env.step(expert(observation))
        total += reward
        assert not terminated
    track = make_track("oval")
    assert total == pytest.approx(((info["arc_length"] - start) % track.length) / track.length, abs=1e-9)
    assert total > 0.05
    _, info = env.reset(seed=3)
    rewards = [env.step([0.0, -0.6])[1] for _ in range(20)]
    assert sum(rewards) < 0


def test_racecar_wall_contact_terminates():
    env = gym.make(RACECAR_ID)
    env.reset(seed=1)
    for step in range(200):
        observation, _, terminated, truncated, _ = env.step([1.0, 1.0])  # full left lock, full throttle
        if terminated:
            break
    assert terminated and not truncated
    assert observation[:100].min() < 0.5  # the lidar sees the wall it hit


@pytest.mark.parametrize("track", ["kidney", "wavy"])
def test_gap_pursuit_drives_a_lap_without_crashing(track):
    env = gym.make(RACECAR_ID, track=track)
    expert = GapPursuit()
    observation, _ = env.reset(seed=0)
    laps, terminated, truncated = 0.0, False, False
    while not (terminated or truncated):
        observation, reward, terminated, truncated, _ = env.step(expert(observation))
        laps += reward
    assert truncated and not terminated
    assert laps > 0.9


# -- drone -----------------------------------------------------------------------------------------------------
def test_hover_rpm_balances_gravity_and_zero_action_holds_height():
    assert 4 * KF * HOVER_RPM**2 == pytest.approx(MASS * 9.8)
    assert HOVER_RPM == pytest.approx(14468, abs=1)
    env = gym.make(HOVER_ID)
    observation, _ = env.reset(seed=0)
    z0 = observation[2]
    for _ in range(30):
        observation, *_ = env.step([0.0])
    assert abs(observation[2] - z0) < 0.01
    assert observation.shape == (27,)


def test_hover_reward_follows_the_distance_to_the_target():
    env = gym.make(HOVER_GOAL_ID, z_target=0.8)
    env.reset(seed=0)
    for _ in range(10):
        observation, reward, _, _, info = env.step([0.5])
        assert reward == pytest.approx(max(0.0, 2.0 - abs(0.8 - info["z"]) ** 4), rel=1e-5)
        assert observation[2] == pytest.approx(0.8 - info["z"], abs=1e-6)  # z replaced by z_target - z


def test_hover_truncates_above_two_metres_and_not_before():
    env = gym.make(HOVER_ID)
    env.reset(seed=0)
    for _ in range(240):
        observation, _, terminated, truncated, info = env.step([1.0])  # full throttle straight up
        assert not terminated
        assert truncated == (info["z"] > 2.0)
        if truncated:
            break
    assert truncated


@pytest.mark.parametrize("z_target", [1.0, 0.6])
def test_hover_pd_expert_settles_at_any_target_and_detuned_does_worse(z_target):
    env = gym.make(HOVER_GOAL_ID, z_target=z_target)
    returns = {}
    for name, controller in {"expert": HoverPD(), "detuned": DetunedHoverPD()}.items():
        controller.start_episode(np.random.default_rng(1))
        observation, _ = env.reset(seed=0)
        total, done = 0.0, False
        while not done:
            observation, reward, terminated, truncated, info = env.step(controller(observation))
            total, done = total + reward, terminated or truncated
        returns[name] = total
        if name == "expert":
            assert abs(info["z"] - z_target) < 0.01
    assert returns["detuned"] < returns["expert"]


def test_evaluate_on_an_env_factory_reports_the_registered_id():
    from functools import partial

    from dtp_course import evaluate

    class Straight:
        def reset(self, target_return=None):
            return self

        def act(self, observations):
            return np.tile([0.0, 0.5], (len(observations), 1)).astype(np.float32)

        def observe(self, rewards):
            return self

    result = evaluate(Straight(), partial(gym.make, RACECAR_ID, track="oval"), episodes=1, seed=0, progress=False)
    assert result.env_id == RACECAR_ID  # so a policy's check_env accepts every track


def test_first_env_prints_nothing_from_pybullet():
    """pybullet's C banner ("pybullet build time: ...", on descriptor 2) must not land in a notebook's outputs."""
    import subprocess
    import sys

    code = ("import gymnasium as gym; from dtp_course.envs import RACECAR_ID; "
            "env = gym.make(RACECAR_ID); env.reset(seed=0); env.close(); print('done')")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert run.stdout == "done\n"
    assert "pybullet" not in run.stderr and "argv[0]" not in run.stdout, run.stderr
