"""The SAC trainer of the locomotion demonstrators: resumable, exactly; refuses checkpoints it cannot continue."""

import dataclasses

import numpy as np
import pytest

pytest.importorskip("jax")

from dtp_course.demonstrators.sac import SACConfig, load_actor, numpy_actor_action, train_sac  # noqa: E402
from dtp_course.errors import CorruptFileError, DTPError  # noqa: E402

TINY = SACConfig(hidden=16, total_steps=1200, random_steps=400, train_every=50, batch_size=32, eval_every=400,
                 eval_episodes=1, checkpoint_every=400, episode_steps=100)


def test_an_interrupted_run_resumes_to_the_same_result(tmp_path):
    whole = train_sac("Hopper-v5", TINY, seed=0, checkpoint_dir=tmp_path / "whole", progress=False)
    cut = train_sac("Hopper-v5", TINY, seed=0, checkpoint_dir=tmp_path / "cut", progress=False, stop_after=500)
    with np.load(cut / "checkpoint.npz") as stopped:
        assert 500 <= len(stopped["buffer/rewards"]) < TINY.total_steps   # it really stopped early
    train_sac("Hopper-v5", TINY, seed=0, checkpoint_dir=cut, progress=False)
    with np.load(whole / "checkpoint.npz") as a, np.load(cut / "checkpoint.npz") as b:
        assert set(a.files) == set(b.files)
        for name in a.files:
            if name != "meta":
                np.testing.assert_array_equal(a[name], b[name], err_msg=name)
    assert (whole / "curve.csv").read_text().splitlines()[1].split(",")[:5] == \
        (cut / "curve.csv").read_text().splitlines()[1].split(",")[:5]


def test_the_saved_actor_acts_in_bounds_and_deterministically(tmp_path):
    folder = train_sac("Hopper-v5", dataclasses.replace(TINY, total_steps=500), seed=1,
                       checkpoint_dir=tmp_path / "run", progress=False)
    actor = load_actor(sorted((folder / "actors").glob("*.npz"))[-1])
    obs = np.random.default_rng(0).normal(size=11)
    action = numpy_actor_action(actor, obs)
    assert action.shape == (3,) and np.all(np.abs(action) <= 1)
    np.testing.assert_array_equal(action, numpy_actor_action(actor, obs))
    noisy = numpy_actor_action(actor, obs, noise=np.ones(3))
    assert np.all(np.abs(noisy) <= 1) and not np.array_equal(noisy, action)


def test_checkpoints_of_another_env_other_settings_or_damaged_are_refused(tmp_path):
    folder = train_sac("Hopper-v5", dataclasses.replace(TINY, total_steps=450), seed=0,
                       checkpoint_dir=tmp_path / "run", progress=False)
    before = (folder / "checkpoint.npz").read_bytes()
    with pytest.raises(DTPError, match="Hopper-v5 run, not Walker2d-v5"):
        train_sac("Walker2d-v5", TINY, seed=0, checkpoint_dir=folder, progress=False)
    with pytest.raises(DTPError, match="other settings"):
        train_sac("Hopper-v5", dataclasses.replace(TINY, hidden=32), seed=0, checkpoint_dir=folder, progress=False)
    assert (folder / "checkpoint.npz").read_bytes() == before   # nothing overwritten
    (folder / "checkpoint.npz").write_bytes(before[: len(before) // 2])
    with pytest.raises(CorruptFileError, match="unreadable"):
        train_sac("Hopper-v5", TINY, seed=0, checkpoint_dir=folder, progress=False)


def test_export_picks_expert_and_medium_and_keeps_the_replay_prefix(tmp_path, monkeypatch):
    from dtp_course.demonstrators import sac_robots

    monkeypatch.setattr(sac_robots, "CHECKPOINTS", tmp_path / "checkpoints")
    monkeypatch.setitem(sac_robots.ROBOTS, "hopper", sac_robots.SACRobot("Hopper-v5", 100.0, TINY))
    train_sac("Hopper-v5", TINY, seed=0, checkpoint_dir=sac_robots.checkpoint_dir("hopper"), progress=False)
    summary = sac_robots.export("hopper", candidates=2, episodes=2, destination=tmp_path / "out")
    assert summary["medium"]["step"] <= summary["expert"]["step"]
    assert summary["expert"]["return_mean"] == max(summary["expert"]["candidates"].values())
    replay_path = tmp_path / "out" / "hopper-sac-replay.npz"
    with np.load(replay_path) as replay:
        assert len(replay["rewards"]) == summary["medium"]["step"] == summary["replay"]["steps"]
        assert replay["episode_ends"].sum() == len(replay["final_observations"]) == summary["replay"]["episodes"]
    with np.load(sac_robots.checkpoint_dir("hopper") / "checkpoint.npz") as checkpoint:
        buffer = {name: checkpoint[f"buffer/{name}"][:summary["medium"]["step"]]
                  for name in ("observations", "actions", "rewards", "next_observations", "terminated")}
    # The episodes read back are the run's transitions, in order, with the actions as taken.
    episodes = sac_robots.replay_episodes(replay_path)
    assert len(episodes) == summary["replay"]["episodes"]
    np.testing.assert_array_equal(np.concatenate([e[1] for e in episodes]), buffer["actions"])
    np.testing.assert_array_equal(np.concatenate([e[2] for e in episodes]), buffer["rewards"])
    np.testing.assert_array_equal(np.concatenate([e[0][:-1] for e in episodes]), buffer["observations"])
    np.testing.assert_array_equal(np.concatenate([e[0][1:] for e in episodes]), buffer["next_observations"])
    assert [e[3] for e in episodes[:-1]] == [bool(buffer["terminated"][i]) for i in
                                           np.cumsum([len(e[2]) for e in episodes[:-1]]) - 1]
    with np.load(tmp_path / "out" / "hopper-sac.npz") as actors:
        assert {key.split("/")[0] for key in actors.files} == {"expert", "medium"}


def test_replay_episodes_cut_at_max_steps_and_refuse_broken_chains():
    from dtp_course.demonstrators.sac_robots import compact_replay, replay_episodes

    obs = np.arange(7, dtype=np.float32)[:, None]             # 6 transitions: episodes of 3 and 3 steps
    buffer = {"observations": obs[:6], "next_observations": obs[1:7].copy(), "actions": np.zeros((6, 1)),
              "rewards": np.arange(6.0), "terminated": np.array([0, 0, 1, 0, 0, 0], bool),
              "truncated": np.zeros(6, bool)}
    buffer["next_observations"][2] = 99.0                       # the first episode ends in its own last observation
    buffer["observations"][3:] = np.array([[10.0], [11.0], [12.0]])   # the second one starts afresh
    buffer["next_observations"][3:] = np.array([[11.0], [12.0], [13.0]])
    replay = compact_replay(buffer)
    assert replay["episode_ends"].tolist() == [False, False, True, False, False, True]

    import io
    handle = io.BytesIO()
    np.savez(handle, **replay)
    handle.seek(0)
    episodes = replay_episodes(handle)
    assert [len(e[2]) for e in episodes] == [3, 3] and [e[3] for e in episodes] == [True, False]
    assert episodes[0][0][:, 0].tolist() == [0, 1, 2, 99] and episodes[1][0][:, 0].tolist() == [10, 11, 12, 13]
    handle.seek(0)
    cut = replay_episodes(handle, max_steps=4)
    assert [len(e[2]) for e in cut] == [3, 1] and cut[1][3] is False and cut[1][0][:, 0].tolist() == [10, 11]

    broken = dict(buffer, next_observations=buffer["next_observations"] + 1.0)
    with pytest.raises(CorruptFileError):
        compact_replay(broken)


def test_the_sac_dataset_actor_samples_reproducibly():
    from dtp_course.demonstrators.sac_datasets import SACActor

    try:
        SACActor("halfcheetah", "expert")._load()
    except DTPError:
        pytest.skip("no exported halfcheetah SAC run")
    observation = np.zeros(17)
    noisy = SACActor("halfcheetah", "expert")
    with pytest.raises(DTPError):
        noisy(observation)                                      # sampling needs start_episode(rng)
    draws = []
    for _ in range(2):
        noisy.start_episode(np.random.default_rng(3))
        draws.append([noisy(observation) for _ in range(3)])
    np.testing.assert_array_equal(draws[0], draws[1])
    assert not np.array_equal(draws[0][0], draws[0][1])         # a fresh sample each step
    clean = SACActor("halfcheetah", "expert", sample=False)
    assert np.array_equal(clean(observation), clean(observation)) and np.all(np.abs(clean(observation)) <= 1)
    with pytest.raises(DTPError):
        SACActor("halfcheetah", "best")


def test_export_without_a_run_is_one_line(tmp_path, monkeypatch, capsys):
    from dtp_course.cli import main
    from dtp_course.demonstrators import sac_robots

    monkeypatch.setattr(sac_robots, "CHECKPOINTS", tmp_path / "checkpoints")
    assert main(["demonstrators", "export", "hopper"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no SAC run to export" in err[0] and not (tmp_path / "checkpoints").exists()
    assert main(["demonstrators", "export", "ant"]) == 2          # an unknown robot: argparse's one line
    assert "invalid choice" in capsys.readouterr().err


def test_the_pen_trains_through_the_cli_and_export_refuses_it(tmp_path, monkeypatch, capsys):
    from dtp_course import cli
    from dtp_course.demonstrators import sac_robots
    from dtp_course.envs.adroit import PEN_ENV_ID

    assert sac_robots.HAND_ROBOTS["pen"].env_id == PEN_ENV_ID and cli.HAND_ROBOT_NAMES == tuple(sac_robots.HAND_ROBOTS)
    assert sac_robots.HAND_ROBOTS["pen"].config.episode_steps == 100      # D4RL's pen episodes
    monkeypatch.setattr(sac_robots, "CHECKPOINTS", tmp_path / "checkpoints")
    monkeypatch.setitem(sac_robots.HAND_ROBOTS, "pen", sac_robots.SACRobot(PEN_ENV_ID, 3076.8,
                                                                           dataclasses.replace(TINY, total_steps=450)))
    assert cli.main(["demonstrators", "train", "pen"]) == 0
    status = sac_robots.status("pen")
    assert (status["env_id"], status["step"]) == (PEN_ENV_ID, 450)
    actor = load_actor(sorted((sac_robots.checkpoint_dir("pen") / "actors").glob("*.npz"))[-1])
    assert numpy_actor_action(actor, np.zeros(45)).shape == (24,)
    played = sac_robots.pen_success(sorted((sac_robots.checkpoint_dir("pen") / "actors").glob("*.npz"))[-1], episodes=2)
    assert played["episodes"] == 2 and played["success_rate"] in (0.0, 0.5, 1.0) and np.isfinite(played["return_mean"])
    summary = sac_robots.export_pen(candidates=1, episodes=2, test_episodes=3, destination=tmp_path / "out")
    assert summary["expert"]["step"] == 400 and summary["bar_met"] == (summary["expert"]["success_rate"] >= 0.5)
    assert summary["evaluation"]["test_block"] == {"episodes": 3, "first_env_seed": sac_robots.PEN_TEST_SEED}
    # chosen on one block, reported on the other: a measurement that tells the blocks apart
    calls = []

    def fake_success(actor_file, episodes=20, seed=sac_robots.CARD_SEED):
        calls.append((episodes, seed))
        return {"success_rate": 0.25 if seed == sac_robots.PEN_TEST_SEED else 0.75, "return_mean": 1.0,
                "episodes": episodes}

    monkeypatch.setattr(sac_robots, "pen_success", fake_success)
    summary = sac_robots.export_pen(candidates=1, episodes=2, test_episodes=3, destination=tmp_path / "out2")
    assert summary["expert"]["success_rate"] == 0.25 and summary["expert"]["choosing_block"]["success_rate"] == 0.75
    assert calls == [(2, sac_robots.CARD_SEED), (3, sac_robots.PEN_TEST_SEED)] and summary["bar_met"] is False
    assert sac_robots.PEN_TEST_SEED >= sac_robots.CARD_SEED + 200        # the default choosing block stays clear
    with pytest.raises(DTPError, match="test block"):
        sac_robots.export_pen(episodes=sac_robots.PEN_TEST_SEED, destination=tmp_path / "out3")
    with pytest.raises(DTPError, match=">= 1"):
        sac_robots.export_pen(test_episodes=0, destination=tmp_path / "out3")
    exported = load_actor(tmp_path / "out" / "pen-sac.npz", prefix="expert/")
    np.testing.assert_array_equal(numpy_actor_action(exported, np.zeros(45)), numpy_actor_action(
        load_actor(sac_robots.checkpoint_dir("pen") / "actors" / "step_0000400.npz"), np.zeros(45)))
    with pytest.raises(DTPError, match="locomotion"):
        sac_robots.export("pen")
    capsys.readouterr()
    assert cli.main(["demonstrators", "export", "pen"]) != 0     # not a choice of export
