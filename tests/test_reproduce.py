"""The experiment grids: settings, resumable CSVs, and models shared by a dataset's cells."""

from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from dtp_course import load_dataset, reproduce
from dtp_course.cli import main
from dtp_course.guided import CriticGuided

PENDULUM = "dtp/pendulum/medium-v0"


def test_settings_of_each_algorithm():
    assert reproduce.policy_settings("dtp-bc")["p"] == 0.0
    assert reproduce.policy_settings("rwdtp")["p"] == reproduce.RWDTP_PARAMS["p"]
    assert reproduce.policy_settings("rcdtp", max_depth=3)["max_depth"] == 3
    guided = reproduce.policy_settings("rcdtp+iql")
    assert guided["n_estimators"] == reproduce.RCDTP_PARAMS["n_estimators"]
    assert guided["n_samples"] == 10 and guided["std"] == 0.2
    assert guided["steps"] == reproduce.QUICK_IQL_BUDGET["steps"]  # tests run in quick mode
    with pytest.raises(ValueError, match="tree policies"):
        reproduce.make_policy("iql", seed=0)


def test_grid_writes_rows_and_resumes(store, tmp_path, monkeypatch):
    cells = [{"dataset_id": PENDULUM, "algorithm": algorithm, "seed": 0, "n_estimators": 5, "max_depth": 3}
             for algorithm in ("rwdtp", "dtp-bc")]
    out = tmp_path / "grid.csv"
    frame = reproduce.run_grid(cells, out, progress=False)
    assert list(frame["algorithm"]) == ["rwdtp", "dtp-bc"] and frame["score"].notna().all()
    assert frame["episodes"].tolist() == [2, 2]  # quick mode: two evaluation episodes

    calls = []
    monkeypatch.setattr(reproduce, "run_cell", lambda *a, **k: calls.append(a) or {})
    again = reproduce.run_grid(cells, out, progress=False)
    assert calls == [] and len(again) == 2  # nothing re-run: the keys hold the full settings
    changed = [{**cells[0], "max_depth": 4}]
    reproduce.run_grid(cells + changed, out, progress=False)
    assert len(calls) == 1  # only the cell with new settings runs


def test_a_datasets_cells_share_the_tree_and_the_critic(store, monkeypatch):
    data = load_dataset(PENDULUM, progress=False)
    trained = []

    def fake_train(name, dataset, seed, progress, steps, seconds):
        trained.append((name, dataset.dataset_id, steps, seconds))
        value = SimpleNamespace(predict_value=lambda s, a: -np.abs(a).sum(axis=1))
        return SimpleNamespace(algo_=value, fit_time_=1.5, reset=lambda target_return=None: None)

    monkeypatch.setattr("dtp_course.baselines.train_baseline", fake_train)
    reproduce._fitted.clear()
    tree, tree_seconds = reproduce._cell_policy(data, "rwdtp", 0, n_estimators=5, max_depth=3)
    guided, guided_seconds = reproduce._cell_policy(data, "rwdtp+iql", 0, n_estimators=5, max_depth=3)
    critic, _ = reproduce._cell_policy(data, "iql", 0)
    assert isinstance(guided, CriticGuided) and guided.policy is tree and guided.critic is critic
    assert guided_seconds == pytest.approx(tree_seconds + 1.5)
    assert trained == [("iql", PENDULUM, 200, 60)]  # one critic for both cells


def test_cli_filters_cells(store, tmp_path, capsys):
    out = tmp_path / "t.csv"
    with pytest.raises(SystemExit, match="no cells"):
        main(["reproduce", "table1", "--seeds", "0", "--algorithm", "rcdtp", "--dataset", "no-such-robot",
              "--out", str(out)])
    assert not out.exists()


def test_paper_table_is_joined_by_cell():
    frame = pd.DataFrame({"dataset_id": ["dtp/hopper/medium-v0"] * 2, "algorithm": ["rwdtp", "rcdtp"],
                          "seed": [0, 0], "score": [60.0, 70.0], "fit_seconds": [1.0, 2.0]})
    table = reproduce.table1_with_paper(frame).set_index("algorithm")
    assert table.loc["rwdtp", "paper"] == 55.01 and table.loc["rcdtp", "paper"] == 61.52


def test_table1_rcdtp_starts_at_the_best_return_capped_at_the_expert(store, tmp_path, monkeypatch):
    data = load_dataset(PENDULUM, progress=False)
    best = float(data.episode_returns().max())
    assert reproduce.capped_target(data) == min(best, data.ref_max_score)
    assert reproduce.capped_target(data.with_rewards(data.rewards * 0 + 1e3)) == data.ref_max_score
    for grid in (reproduce.table1_cells, reproduce.adroit_cells):
        assert {c.get("target") for c in grid([0]) if c["algorithm"] == "rcdtp"} == {"capped"}

    targets = []
    monkeypatch.setattr(reproduce, "evaluate", lambda policy, dataset, target_return=None, **kw: targets.append(
        target_return) or SimpleNamespace(mean_return=0.0, returns=[0.0], mean_score=0.0))
    cells = [{"dataset_id": PENDULUM, "algorithm": "rcdtp", "seed": 0, "n_estimators": 5, "max_depth": 3, **extra}
             for extra in ({}, {"target": "capped"})]
    frame = reproduce.run_grid(cells, tmp_path / "grid.csv", progress=False)
    assert targets == [None, reproduce.capped_target(data)] and len(frame) == 2
    assert "target" not in frame["settings"][1]  # the target is not a fit setting: both cells share one fit


def test_the_seeds_of_a_cell_evaluate_different_episodes():
    episodes = 10
    blocks = [set(range(reproduce.evaluation_seed(s, episodes), reproduce.evaluation_seed(s, episodes) + episodes))
              for s in range(5)]
    assert all(not (a & b) for i, a in enumerate(blocks) for b in blocks[i + 1:])
    assert reproduce.evaluation_seed(0, episodes) == 10_000  # seed 0 rows stay as they were
