"""Adroit: the palm kinematics, the servo conversion, the scripted demonstrators and their datasets."""

import gymnasium as gym
import mujoco
import numpy as np
import pytest

from dtp_course.store import load_dataset
from dtp_course.demonstrators import adroit


def test_private_kinematics_puts_the_palm_where_the_env_does():
    kinematics = adroit.HandKinematics("AdroitHandRelocate-v1", adroit.RelocateDemonstrator.arm_joints)
    env = gym.make("AdroitHandRelocate-v1")
    observation, _ = env.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(15):
        observation, *_ = env.step(rng.uniform(-0.5, 0.5, env.action_space.shape))
    data = env.unwrapped.data
    mujoco.mj_kinematics(env.unwrapped.model, data)  # after mj_step, site_xpos lags qpos by one substep
    np.testing.assert_allclose(kinematics.palm(data.qpos[:30]), data.site_xpos[kinematics.palm_site], atol=1e-9)


def test_door_recovers_the_hidden_slide_joint_from_the_palm():
    demonstrator = adroit.DoorDemonstrator()
    env = gym.make("AdroitHandDoor-v1")
    observation, _ = env.reset(seed=0)
    for _ in range(20):
        observation, *_ = env.step(np.full(28, 0.4, np.float32))
    state = demonstrator.read(observation)
    # The observed palm is from the last substep's start, so allow a few mm.
    np.testing.assert_allclose(state["q"][0], env.unwrapped.data.qpos[0], atol=5e-3)


def test_to_action_inverts_the_servo_law():
    """Arm servos settle at q = 2.5 * ctrl, fingers at q = ctrl; the env maps [-1, 1] to ctrlrange."""
    kinematics = adroit.HandKinematics("AdroitHandDoor-v1", ("ARTz",))
    targets = np.zeros(kinematics.n_actuators)
    targets[kinematics.joint("ARRx")] = 0.5
    targets[kinematics.joint("FFJ2")] = 1.0
    action = kinematics.to_action(targets)
    ctrl = kinematics.act_mean + action * kinematics.act_rng
    assert ctrl[kinematics.joint("ARRx")] == pytest.approx(0.2)
    assert ctrl[kinematics.joint("FFJ2")] == pytest.approx(1.0)


def test_servo_reaches_an_arm_target_converted_by_to_action():
    kinematics = adroit.HandKinematics("AdroitHandRelocate-v1", ("ARTx",))
    env = gym.make("AdroitHandRelocate-v1")
    env.reset(seed=0)
    targets = np.zeros(kinematics.n_actuators)
    targets[kinematics.joint("ARRz")] = 0.3
    for _ in range(100):
        env.step(kinematics.to_action(targets))
    assert env.unwrapped.data.qpos[kinematics.joint("ARRz")] == pytest.approx(0.3, abs=0.02)


def test_success_needs_the_goal_held_for_d4rl_steps():
    assert adroit.episode_success([True] * 25, "door")
    assert not adroit.episode_success([True] * 24 + [False] * 176, "door")
    assert adroit.episode_success([True] * 20, "pen")


def test_relocate_demonstrator_moves_the_ball_to_the_target():
    result = adroit.measure_demonstrator("relocate", episodes=5, seed=0)  # 48/50 over seeds 0..49
    assert result["success_rate"] == 1.0
    assert result["mean_return"] > 500  # the ball sits within 5 cm of the target for many steps


def test_relocate_demonstrator_action_is_a_function_of_observation_and_phase():
    """No servo memory: wiping the IK's integral and previous-q state mid-episode leaves the action unchanged."""
    env = gym.make("AdroitHandRelocate-v1")
    demonstrator = adroit.RelocateDemonstrator()
    demonstrator.start_episode(np.random.default_rng(0))
    observation, _ = env.reset(seed=1)
    for _ in range(30):  # into the reach, where the old PID had built up bias and velocity
        observation, *_ = env.step(demonstrator(observation))
    phase, phase_steps = demonstrator.phase, demonstrator.phase_steps
    with_memory = demonstrator(observation)
    demonstrator.phase, demonstrator.phase_steps, demonstrator.memory = phase, phase_steps, {}
    np.testing.assert_array_equal(demonstrator(observation), with_memory)


@pytest.mark.parametrize("seed", [0, 3])
def test_door_demonstrator_opens_the_door(seed):
    """Latch turned, door past 1.35 rad for 25 steps. It solves 48 of env seeds 0..49; the lever pull of
    2026-12-12 solved 2 (seed 3 among them; on seed 0 it stopped at 0.97 rad)."""
    env = gym.make("AdroitHandDoor-v1")
    demonstrator = adroit.DoorDemonstrator()
    demonstrator.start_episode(np.random.default_rng(seed))
    observation, _ = env.reset(seed=seed)
    successes = []
    for _ in range(adroit.TASKS["door"][1]):
        observation, _, _, _, info = env.step(demonstrator(observation))
        successes.append(info["success"])
    assert observation[27] > 1.3  # the latch was pressed past the bolt
    assert adroit.episode_success(successes, "door")


def test_hammer_demonstrator_drives_the_nail_in():
    """Env seed 3 has one of the lowest boards (nail head 0.113 m high), the case an earlier posture missed."""
    env = gym.make("AdroitHandHammer-v1")
    demonstrator = adroit.HammerDemonstrator()
    demonstrator.start_episode(np.random.default_rng(3))
    observation, _ = env.reset(seed=3)
    nail_start = observation[42:45].copy()
    successes = []
    for _ in range(adroit.TASKS["hammer"][1]):
        observation, _, _, _, info = env.step(demonstrator(observation))
        successes.append(info["success"])
    assert np.linalg.norm(observation[42:45] - nail_start) > 0.08  # driven most of its 9 cm
    assert adroit.episode_success(successes, "hammer")


@pytest.mark.parametrize("task", sorted(adroit.TASKS))
def test_demonstrator_is_reproducible(task, demonstrator_actions):
    env_id = adroit.TASKS[task][0]
    runs = [demonstrator_actions(adroit.DEMONSTRATORS[task](action_noise=0.1), env_id, seed=7, steps=30)
            for _ in range(2)]
    np.testing.assert_array_equal(runs[0], runs[1])
    assert runs[0].shape == (30, gym.make(env_id).action_space.shape[0]) and np.abs(runs[0]).max() <= 1


@pytest.mark.parametrize("task, version", [("door", 0), ("pen", 0), ("pen", 1)])
def test_quick_dataset_has_d4rl_episode_lengths_and_is_deterministic(store, tmp_path, monkeypatch, task, version):
    dataset = load_dataset(f"dtp/{task}/expert-v{version}", progress=False)
    env_id, steps, _ = adroit.TASKS[task]
    assert dataset.env_id == env_id
    assert np.all(np.diff(np.flatnonzero(np.r_[dataset.episode_starts, True])) == steps)
    assert dataset.observations.shape == (4 * steps, gym.make(env_id).observation_space.shape[0])
    assert np.isfinite([dataset.ref_min_score, dataset.ref_max_score]).all()

    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "again"))
    again = load_dataset(f"dtp/{task}/expert-v{version}", progress=False)
    np.testing.assert_array_equal(dataset.actions, again.actions)
    np.testing.assert_array_equal(dataset.observations, again.observations)


def test_pen_v1_is_the_sac_actors_own_samples(store):
    """dtp/pen/expert-v1: actions drawn from the exported actor's Gaussian, the reference its noise-free mean."""
    from dtp_course.demonstrators.sac import load_actor, numpy_actor_action
    from dtp_course.demonstrators.sac_datasets import SACActor, required_files
    from dtp_course.errors import DTPError

    dataset = load_dataset("dtp/pen/expert-v1", progress=False)
    actor = load_actor(required_files("pen")[0], prefix="expert/")
    means = np.array([numpy_actor_action(actor, o) for o in dataset.observations[:50]])
    gaps = np.abs(dataset.actions[:50] - means)
    assert np.abs(dataset.actions).max() <= 1 and gaps.max() > 1e-3       # sampled, not the mean
    assert np.median(gaps) < 0.5                                            # but around it
    assert [path.name for path in required_files("pen")] == ["pen-sac.npz", "pen-sac.json"]   # no replay prefix
    with pytest.raises(DTPError, match="expert actor only"):
        SACActor("pen", "medium")
