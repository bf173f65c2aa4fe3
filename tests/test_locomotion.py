"""The committed ARS runs and the locomotion datasets made from them (quick mode)."""

import json

import numpy as np
import pytest

from dtp_course.store import load_dataset
from dtp_course.demonstrators import locomotion
from dtp_course.demonstrators.ars import replay_rollouts
from dtp_course.rollout import rollout_steps


@pytest.mark.parametrize("robot", sorted(locomotion.ROBOTS))
def test_committed_run_has_a_medium_before_its_expert(robot):
    run = locomotion.load_run(robot)
    chosen = locomotion.checkpoints(run)
    assert 0 < chosen["medium"] < chosen["expert"] < len(run.steps)
    summary = json.loads(locomotion.run_path(robot).with_suffix(".json").read_text())
    assert summary["medium"]["iteration"] == chosen["medium"]
    assert summary["medium"]["return_mean"] < summary["expert"]["return_mean"]


def test_replayed_rollouts_are_the_training_rollouts():
    run = locomotion.load_run("hopper")
    returns = [episode.rewards.sum() for _, episode in replay_rollouts(run, [0, 1], progress=False)]
    np.testing.assert_allclose(np.reshape(returns, (2, -1)).mean(axis=1), run.train_return[:2])


def test_rollout_steps_stops_at_exactly_n_steps():
    episodes = rollout_steps("Pendulum-v1", lambda observation: np.zeros(1, np.float32), 450, seed=0, progress=False)
    assert [len(episode.rewards) for episode in episodes] == [200, 200, 50]
    assert episodes[-1].truncations[-1] and not episodes[-1].truncations[:-1].any()
    assert [episode.seed for episode in episodes] == [0, 1, 2]


def test_quick_hopper_datasets_follow_d4rl_definitions(store):
    medium = load_dataset("dtp/hopper/medium-v0", progress=False)
    expert = load_dataset("dtp/hopper/expert-v0", progress=False)
    both = load_dataset("dtp/hopper/medium-expert-v0", progress=False)
    assert len(medium) == len(expert) == locomotion.QUICK_DATA_STEPS
    np.testing.assert_array_equal(both.observations, np.concatenate([medium.observations, expert.observations]))
    assert len(medium.observation_names) == 11 and medium.observation_names[0] == "torso z"
    assert medium.ref_min_score < medium.episode_returns().mean() < expert.episode_returns().mean()
    assert medium.ref_min_score == expert.ref_min_score and medium.ref_max_score == expert.ref_max_score

    replay = load_dataset("dtp/hopper/medium-replay-v0", progress=False)
    run = locomotion.load_run("hopper")
    n_iterations = len(range(0, locomotion.checkpoints(run)["medium"], locomotion.QUICK_REPLAY_STRIDE))
    assert replay.n_episodes == 2 * run.config.n_directions * n_iterations


def test_quick_v1_hopper_datasets_follow_d4rl_definitions_and_their_seeds(store):
    """The SAC-made v1 sets, as D4RL defines them: medium-expert is medium then expert, medium-replay is the
    committed replay prefix with the actions as taken, and the same seed makes the same medium set again."""
    from dtp_course.demonstrators import sac_datasets
    from dtp_course.demonstrators.sac_robots import replay_episodes
    from dtp_course.recipes import recipes

    medium, expert, both, replay = (load_dataset(f"dtp/hopper/{kind}-v1", progress=False)
                                    for kind in ("medium", "expert", "medium-expert", "medium-replay"))
    assert len(medium) == len(expert) == len(replay) == sac_datasets.QUICK_DATA_STEPS
    for name in ("observations", "actions", "rewards"):
        np.testing.assert_array_equal(getattr(both, name),
                                      np.concatenate([getattr(medium, name), getattr(expert, name)]))
    assert medium.episode_returns().mean() < expert.episode_returns().mean()
    assert (medium.ref_min_score, medium.ref_max_score) == (expert.ref_min_score, expert.ref_max_score)

    prefix = replay_episodes(sac_datasets.required_files("hopper")[2], max_steps=sac_datasets.QUICK_DATA_STEPS)
    np.testing.assert_array_equal(replay.actions, np.concatenate([actions for _, actions, _, _ in prefix]))
    np.testing.assert_array_equal(replay.observations, np.concatenate([obs[:-1] for obs, _, _, _ in prefix]))
    assert replay.n_episodes == len(prefix)

    recipe = recipes()["dtp/hopper/medium-v1"]
    again = sac_datasets.make_episodes("hopper", recipe.env_id, "medium", recipe.seed, progress=False)
    np.testing.assert_array_equal(np.concatenate([episode.actions for episode in again]), medium.actions)
