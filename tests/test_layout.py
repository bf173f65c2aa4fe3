"""The package's architecture: light imports, no cycles, scikit-learn estimators, one policy protocol,
and the latent bugs of the old layout (each test here fails on the code before the fix)."""

import ast
import json
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from sklearn.base import clone
from sklearn.model_selection import ParameterGrid

import dtp_course
from dtp_course import OfflineDataset, RCDTP, RWDTP
from dtp_course.dataset import flat_space, flatten_observations
from dtp_course.errors import InvalidInputError
from dtp_course.protocols import Demonstrator, Policy

PACKAGE = Path(dtp_course.__file__).parent
FAST = dict(n_estimators=5, max_depth=3, verbose=False)


def _imported_after(statement):
    code = f"import sys; {statement}; print(' '.join(sorted(m.split('.')[0] for m in sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return set(out.stdout.split())


def test_import_dtp_course_builds_nothing_and_imports_nothing_heavy():
    modules = _imported_after("import dtp_course")
    heavy = {"xgboost", "torch", "d3rlpy", "minari", "mujoco", "pybullet", "gymnasium_robotics", "jax", "sklearn",
             "scipy", "numba", "matplotlib"}
    assert not modules & heavy, f"import dtp_course pulled in {sorted(modules & heavy)}"


def test_returns_module_imports_numpy_only():
    modules = _imported_after("import dtp_course.returns")
    assert not modules & {"scipy", "xgboost", "gymnasium_robotics", "minari", "numba"}


def test_no_module_imports_the_store_or_recipes_but_the_store_and_the_cli():
    """The layers: only the store reads recipes; nothing below the store imports it (no cycle)."""
    allowed = {"store.py", "cli.py", "__init__.py"}
    offenders = []
    for path in PACKAGE.rglob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[-1] == "recipes":
                if path.name not in allowed:
                    offenders.append(f"{path.relative_to(PACKAGE)} imports recipes")
            if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[-1] == "store":
                if path.parts[-2] == "demonstrators" or path.name in ("dataset.py", "minari_io.py", "recipes.py"):
                    offenders.append(f"{path.relative_to(PACKAGE)} imports the store")
    assert not offenders, offenders


def test_clone_keeps_xgboost_parameters_and_repr_shows_changed_ones():
    policy = RWDTP(p=4.0, max_bin=64, subsample=0.5)
    copy = clone(policy)
    assert copy.get_params()["max_bin"] == 64 and copy.xgb_params == {"max_bin": 64, "subsample": 0.5}
    assert repr(RCDTP(n_estimators=300, max_bin=64)) == "RCDTP(max_bin=64, n_estimators=300)"
    assert "object at 0x" not in repr(policy)


def test_parameter_grid_sweeps_policy_and_xgboost_parameters(line_dataset):
    base = RWDTP(**FAST)
    fitted = [clone(base).set_params(**params).fit(line_dataset) for params in ParameterGrid(
        {"p": [0.0, 2.0], "max_bin": [16, 64]})]
    assert sorted((f.p, f.xgb_params["max_bin"]) for f in fitted) == [(0.0, 16), (0.0, 64), (2.0, 16), (2.0, 64)]
    assert all(hasattr(f, "model_") and f.model_.get_params()["max_bin"] == f.xgb_params["max_bin"] for f in fitted)
    with pytest.raises(InvalidInputError, match="no parameter 'max_bins'"):
        clone(base).set_params(max_bins=64)


def test_save_and_load_share_one_list_of_fitted_attributes(tmp_path, line_dataset):
    policy = RCDTP(**FAST).fit(line_dataset)
    loaded = RCDTP.load(policy.save(tmp_path / "p.json"))
    for name in ("action_space_", "observation_dim_", "feature_names_", "fit_time_", "env_id_", "dataset_id_",
                 "ref_min_score_", "ref_max_score_", "max_return_"):
        assert getattr(loaded, name) == getattr(policy, name), name
    np.testing.assert_array_equal(loaded.feature_importances_, policy.feature_importances_)


def test_a_newer_policy_file_version_is_refused(tmp_path, line_dataset):
    from dtp_course.errors import CorruptFileError

    path = RWDTP(**FAST).fit(line_dataset).save(tmp_path / "p.json")
    document = json.loads(path.read_text())
    document["format_version"] = 99
    path.write_text(json.dumps(document))
    with pytest.raises(CorruptFileError, match="version 99"):
        RWDTP.load(path)


def test_policies_and_demonstrators_follow_their_protocols(line_dataset):
    from dtp_course.demonstrators import GaussianNoise, RandomPolicy, pendulum_expert
    from dtp_course.demonstrators.racecar import GapPursuit

    for policy in (RWDTP(**FAST).fit(line_dataset), RCDTP(**FAST).fit(line_dataset)):
        assert isinstance(policy, Policy) and not isinstance(policy, Demonstrator)
        assert policy.reset().observe(np.zeros(1)) is None
    box = spaces.Box(-2.0, 2.0, (1,), np.float32)
    for demonstrator in (RandomPolicy(box), GaussianNoise(pendulum_expert, box, (0.1, 0.2)), GapPursuit()):
        assert isinstance(demonstrator, Demonstrator) and not isinstance(demonstrator, Policy)


def test_one_rollout_runs_a_policy_and_a_demonstrator_alike(line_dataset):
    from dtp_course.demonstrators import pendulum_expert
    from dtp_course.rollout import run_episode

    env = gym.make("Pendulum-v1")
    expert = run_episode(pendulum_expert, env, seed=3)
    assert len(expert) == 200 and expert.observations.shape == (201, 3)
    data = OfflineDataset.from_arrays(expert.observations[:-1], expert.actions, expert.rewards,
                                      np.r_[True, np.zeros(199, bool)], env.action_space, env_id="Pendulum-v1")
    policy = RWDTP(**FAST).fit(data)
    again = run_episode(policy, env, seed=3)
    np.testing.assert_array_equal(again.actions, policy.predict(again.observations[:-1]))


# ----------------------------------------------------------------------------- latent bugs of the old layout

def _discrete_dataset(labels, space):
    obs = np.arange(len(labels), dtype=np.float32)[:, None]
    starts = np.zeros(len(labels), bool)
    starts[0] = True
    return OfflineDataset.from_arrays(obs, labels, np.ones(len(labels)), starts, space)


def test_discrete_actions_with_start_1_fit_and_act_in_the_space():
    labels = np.repeat([1, 2], 50)   # the old code handed XGBoost labels 1, 2 and added start back on predict
    policy = RWDTP(p=0.0, **FAST).fit(_discrete_dataset(labels, spaces.Discrete(2, start=1)))
    assert set(policy.predict(np.arange(100, dtype=np.float32)[:, None])) == {1, 2}
    assert policy.act(np.array([0.0], np.float32)) == 1 and policy.act(np.array([99.0], np.float32)) == 2


def test_a_class_missing_from_the_data_is_not_an_xgboost_error():
    labels = np.repeat([0, 2], 50)    # Discrete(3) without a single 1
    policy = RWDTP(p=0.0, **FAST).fit(_discrete_dataset(labels, spaces.Discrete(3)))
    assert set(policy.predict(np.arange(100, dtype=np.float32)[:, None])) == {0, 2}


def test_dict_observations_flatten_to_the_width_of_their_space():
    space = spaces.Dict({"pos": spaces.Box(-1, 1, (2,)), "room": spaces.Discrete(4)})
    batch = {"pos": np.zeros((3, 2)), "room": np.array([0, 3, 1])}
    flat = flatten_observations(space, batch)
    assert flat.shape == (3, 3) and flat_space(space).shape == (3,)   # was (6,): one-hot for the space only
    assert flat_space(space).contains(flat[1])


def test_fit_cache_tells_datasets_apart_by_their_observations(line_dataset, store):
    import dataclasses

    from dtp_course.fit_cache import fit_path

    other = dataclasses.replace(line_dataset, observations=np.asarray(line_dataset.observations) * 0.5,
                                next_observations=np.asarray(line_dataset.next_observations) * 0.5)
    settings = {"p": 1.0}
    assert fit_path(line_dataset, "rwdtp", 0, settings) != fit_path(other, "rwdtp", 0, settings)
