import numpy as np

from dtp_course.demonstrators.ars import ARSConfig, ARSRun, LinearPolicy, _RunningStats, replay_rollouts, train_ars

SMALL = ARSConfig(n_directions=2, top_directions=1, total_steps=600, episode_steps=50, eval_every=2, eval_episodes=1)


def test_running_stats_match_numpy_over_batches():
    rng = np.random.default_rng(0)
    data = rng.normal(3.0, 2.0, (500, 4))
    stats = _RunningStats(4)
    for chunk in np.array_split(data, 7):
        stats.push_batch(chunk)
    np.testing.assert_allclose(stats.mean, data.mean(axis=0))
    np.testing.assert_allclose(stats.std, data.std(axis=0, ddof=1))


def test_ars_is_seeded_and_its_policies_save(tmp_path):
    first = train_ars("Pendulum-v1", SMALL, seed=1, progress=False)
    second = train_ars("Pendulum-v1", SMALL, seed=1, progress=False)
    other = train_ars("Pendulum-v1", SMALL, seed=2, progress=False)
    np.testing.assert_array_equal(first.final.weights, second.final.weights)
    assert not np.array_equal(first.final.weights, other.final.weights)
    assert first.steps[-1] >= 600 and first.final.weights.shape == (1, 3)
    loaded = LinearPolicy.load(first.final.save(tmp_path / "policy.npz"))
    observation = np.array([1.0, 0.0, 0.5], dtype=np.float32)
    np.testing.assert_array_equal(loaded(observation), first.final(observation))
    assert -2.0 <= loaded(observation * 100)[0] <= 2.0  # clipped to the action space


def test_run_file_round_trips_and_replays_training_exactly(tmp_path):
    run = train_ars("Pendulum-v1", SMALL, seed=3, progress=False)
    loaded = ARSRun.load(run.save(tmp_path / "run.npz"))
    assert loaded.config == run.config and loaded.env_id == "Pendulum-v1"
    np.testing.assert_array_equal(loaded.weights, run.weights)
    replayed = [episode.rewards.sum() for _, episode in replay_rollouts(loaded, range(len(run.steps)), progress=False)]
    per_iteration = np.reshape(replayed, (len(run.steps), 2 * SMALL.n_directions)).mean(axis=1)
    np.testing.assert_allclose(per_iteration, run.train_return)
    assert len(run.eval_iteration) == len(run.eval_return) == int(np.ceil(len(run.steps) / 2))
