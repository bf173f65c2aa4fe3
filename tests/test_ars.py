import numpy as np

from dtp_course.demonstrators.ars import ARSConfig, LinearPolicy, _RunningStats, train_ars


def test_running_stats_match_numpy_over_batches():
    rng = np.random.default_rng(0)
    data = rng.normal(3.0, 2.0, (500, 4))
    stats = _RunningStats(4)
    for chunk in np.array_split(data, 7):
        stats.push_batch(chunk)
    np.testing.assert_allclose(stats.mean, data.mean(axis=0))
    np.testing.assert_allclose(stats.std, data.std(axis=0, ddof=1))


def test_ars_smoke_run_is_seeded_and_saves(tmp_path):
    config = ARSConfig(n_directions=2, top_directions=1, total_steps=400, episode_steps=50)
    first, history = train_ars("Pendulum-v1", config, seed=1, progress=False)
    second, _ = train_ars("Pendulum-v1", config, seed=1, progress=False)
    np.testing.assert_array_equal(first.weights, second.weights)
    assert history[-1]["steps"] >= 400 and first.weights.shape == (1, 3)
    loaded = LinearPolicy.load(first.save(tmp_path / "policy.npz"))
    observation = np.array([1.0, 0.0, 0.5], dtype=np.float32)
    np.testing.assert_array_equal(loaded(observation), first(observation))
    assert -2.0 <= loaded(observation * 100)[0] <= 2.0  # clipped to the action space
