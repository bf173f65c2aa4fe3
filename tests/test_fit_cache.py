"""Fits kept on disk: named by data, settings and (only where it matters) the seed."""

import numpy as np
import pytest

from dtp_course import RCDTP, RWDTP
from dtp_course import fit_cache


def test_without_subsampling_the_seed_does_not_change_the_trees(line_dataset):
    settings = dict(n_estimators=5, max_depth=3, verbose=False)
    first, second = (RWDTP(p=2.0, seed=seed, **settings).fit(line_dataset) for seed in (0, 1))
    observations = line_dataset.observations
    np.testing.assert_array_equal(first.predict(observations), second.predict(observations))
    assert not fit_cache.seed_matters(settings)

    sampled = [RWDTP(p=2.0, seed=seed, subsample=0.5, **settings).fit(line_dataset) for seed in (0, 1)]
    assert not np.array_equal(sampled[0].predict(observations), sampled[1].predict(observations))
    assert fit_cache.seed_matters({"subsample": 0.5})
    assert fit_cache.fit_path(line_dataset, "rwdtp", 0, {"subsample": 0.5}) != \
        fit_cache.fit_path(line_dataset, "rwdtp", 1, {"subsample": 0.5})
    assert fit_cache.fit_path(line_dataset, "rwdtp", 0, settings) == fit_cache.fit_path(line_dataset, "rwdtp", 1, settings)


def test_a_kept_fit_is_read_back_not_refitted(line_dataset, store, monkeypatch):
    settings = dict(n_estimators=5, max_depth=3)
    path = fit_cache.fit_path(line_dataset, "rcdtp", 0, settings)
    fitted = fit_cache.fit_or_load(RCDTP(seed=0, verbose=False, **settings), line_dataset, path)
    assert path.exists() and path.parent == fit_cache.models_root()

    monkeypatch.setattr(RCDTP, "fit", lambda self, data: pytest.fail("refitted a kept fit"))
    loaded = fit_cache.fit_or_load(RCDTP(seed=3, verbose=False, **settings), line_dataset, path)
    assert loaded.fit_time_ == fitted.fit_time_ and loaded.max_return_ == fitted.max_return_
    for policy in (fitted, loaded):
        policy.reset(target_return=[fitted.max_return_] * 3)
    np.testing.assert_array_equal(fitted.act(line_dataset.observations[:3]), loaded.act(line_dataset.observations[:3]))


def test_new_rewards_or_a_broken_file_mean_a_new_fit(line_dataset, store):
    settings = dict(n_estimators=3, max_depth=2)
    delayed = line_dataset.with_rewards(line_dataset.rewards[::-1].copy())
    assert fit_cache.fit_path(line_dataset, "rwdtp", 0, settings) != fit_cache.fit_path(delayed, "rwdtp", 0, settings)
    path = fit_cache.fit_path(line_dataset, "rwdtp", 0, settings)
    path.parent.mkdir(parents=True)
    path.write_text('{"format": "trunc')
    policy = fit_cache.fit_or_load(RWDTP(seed=0, verbose=False, **settings), line_dataset, path)
    assert hasattr(policy, "model_") and path.read_text().startswith("{")
    assert type(fit_cache.fit_or_load(RWDTP(verbose=False, **settings), line_dataset, path)) is RWDTP


def test_behaviour_cloning_fits_do_not_depend_on_rewards(line_dataset):
    delayed = line_dataset.with_rewards(line_dataset.rewards[::-1].copy())
    bc = dict(p=0.0, n_estimators=3, max_depth=2)
    assert fit_cache.fit_path(line_dataset, "rwdtp", 0, bc) == fit_cache.fit_path(delayed, "rwdtp", 0, bc)
    first, second = (RWDTP(verbose=False, **bc).fit(data) for data in (line_dataset, delayed))
    np.testing.assert_array_equal(first.predict(line_dataset.observations), second.predict(line_dataset.observations))
    weighted = dict(bc, p=1.0)
    assert fit_cache.fit_path(line_dataset, "rwdtp", 0, weighted) != fit_cache.fit_path(delayed, "rwdtp", 0, weighted)
    assert fit_cache.fit_path(line_dataset, "rcdtp", 0, bc) != fit_cache.fit_path(delayed, "rcdtp", 0, bc)
