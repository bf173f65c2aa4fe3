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
    with np.load(tmp_path / "out" / "hopper-sac-replay.npz") as replay:
        assert len(replay["rewards"]) == summary["medium"]["step"] == summary["replay"]["steps"]
        assert replay["terminated"].sum() + replay["truncated"].sum() == summary["replay"]["episodes"]
        with np.load(sac_robots.checkpoint_dir("hopper") / "checkpoint.npz") as checkpoint:
            np.testing.assert_array_equal(replay["actions"], checkpoint["buffer/actions"][:len(replay["actions"])])
    with np.load(tmp_path / "out" / "hopper-sac.npz") as actors:
        assert {key.split("/")[0] for key in actors.files} == {"expert", "medium"}
