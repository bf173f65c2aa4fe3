"""The experiment grids: settings, resumable CSVs, stale rows, and models shared by a dataset's cells."""

import importlib
import json
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from dtp_course import experiments, load_dataset
from dtp_course.cli import main
from dtp_course.errors import DTPError, InvalidInputError
from dtp_course.experiments import grid, settings
from dtp_course.experiments.grid import Algorithm, cell_settings
from dtp_course.guided import CriticGuided

PENDULUM = "dtp/pendulum/medium-v0"


def test_settings_of_each_algorithm():
    cell = {"dataset_id": PENDULUM, "seed": 0}
    assert cell_settings({**cell, "algorithm": "dtp-bc"})["p"] == 0.0
    assert cell_settings({**cell, "algorithm": "rwdtp"})["p"] == settings.TREE_DEFAULTS["rwdtp"]["p"]
    assert cell_settings({**cell, "algorithm": "rcdtp", "max_depth": 3})["max_depth"] == 3
    guided = cell_settings({**cell, "algorithm": "rcdtp+iql"})
    assert guided["n_estimators"] == settings.TREE_DEFAULTS["rcdtp"]["n_estimators"]
    assert guided["n_samples"] == 10 and guided["std"] == 0.2
    assert guided["steps"] == settings.QUICK_IQL_BUDGET.steps  # tests run in quick mode


def test_algorithm_names_parse_into_their_parts():
    assert Algorithm.parse("rcdtp+iql") == Algorithm(tree="rcdtp", critic="iql")
    assert Algorithm.parse("bc") == Algorithm(neural="bc")
    assert Algorithm.parse("dtp-bc") == Algorithm(tree="dtp-bc")
    for bad in ("rwdtp+", "iql+rwdtp", "cql", "dt+iql", 3):
        with pytest.raises(InvalidInputError, match="unknown algorithm"):
            Algorithm.parse(bad)


def test_grid_writes_rows_and_resumes(store, tmp_path, monkeypatch):
    cells = [{"dataset_id": PENDULUM, "algorithm": algorithm, "seed": 0, "n_estimators": 5, "max_depth": 3}
             for algorithm in ("rwdtp", "dtp-bc")]
    out = tmp_path / "grid.csv"
    frame = experiments.run_grid(cells, out, progress=False)
    assert list(frame["algorithm"]) == ["rwdtp", "dtp-bc"] and frame["score"].notna().all()
    assert frame["episodes"].tolist() == [2, 2]  # quick mode: two evaluation episodes
    assert frame["data_sha256"].str.len().eq(64).all()

    calls = []
    monkeypatch.setattr(grid, "run_cell", lambda *a, **k: calls.append(a) or {})
    again = experiments.run_grid(cells, out, progress=False)
    assert calls == [] and len(again) == 2  # nothing re-run: the keys hold the full settings
    changed = [{**cells[0], "max_depth": 4}]
    experiments.run_grid(cells + changed, out, progress=False)
    assert len(calls) == 1  # only the cell with new settings runs


def _add_rows(out, writer, n):
    for i in range(n):
        grid.add_row(out, {"key": f"{writer}-{i}", "score": i})


def test_two_processes_adding_rows_to_one_csv_keep_each_others_rows(tmp_path):
    # spawn, not fork: a worker that ran the SAC tests has JAX loaded, and forking its threads can deadlock
    import multiprocessing

    out = tmp_path / "grid.csv"
    workers = [multiprocessing.get_context("spawn").Process(target=_add_rows, args=(out, w, 40)) for w in "ab"]
    for worker in workers:
        worker.start()
    for worker in workers:
        worker.join()
    keys = set(pd.read_csv(out)["key"])
    assert keys == {f"{w}-{i}" for w in "ab" for i in range(40)}
    grid.add_row(out, {"key": "a-0", "score": 99})  # the same key again replaces its row
    frame = pd.read_csv(out)
    assert len(frame) == 80 and frame.set_index("key").loc["a-0", "score"] == 99


def test_rows_computed_on_other_data_are_refused_then_recomputed(store, tmp_path):
    cells = [{"dataset_id": PENDULUM, "algorithm": "rwdtp", "seed": 0, "n_estimators": 5, "max_depth": 3}]
    out = tmp_path / "grid.csv"
    experiments.run_grid(cells, out, progress=False)
    frame = pd.read_csv(out)
    frame.loc[0, "data_sha256"] = "0" * 64   # as if the dataset had been remade since
    frame.to_csv(out, index=False)
    with pytest.raises(DTPError, match="other data"):
        experiments.run_grid(cells, out, progress=False)
    again = experiments.run_grid(cells, out, progress=False, on_stale="recompute")
    assert len(again) == 1 and again["data_sha256"][0] != "0" * 64
    assert pd.read_csv(tmp_path / "grid_stale.csv", dtype=str)["data_sha256"][0] == "0" * 64


def test_a_datasets_cells_share_the_tree_and_the_critic(store, monkeypatch):
    data = load_dataset(PENDULUM, progress=False)
    trained = []

    def fake_train(name, dataset, seed, progress, steps, seconds, **validation):
        trained.append((name, dataset.dataset_id, steps, seconds))
        value = SimpleNamespace(predict_value=lambda s, a: -np.abs(a).sum(axis=1))
        return SimpleNamespace(algo_=value, fit_time_=1.5, reset=lambda target_return=None: None,
                               save=lambda path: None)   # a grid keeps its critic (read back by a later process)

    monkeypatch.setattr("dtp_course.baselines.train_baseline", fake_train)
    memo = grid.FitMemo()
    cell = {"dataset_id": PENDULUM, "seed": 0, "n_estimators": 5, "max_depth": 3}
    tree, tree_seconds = grid.cell_policy(data, {**cell, "algorithm": "rwdtp"}, memo)
    guided, guided_seconds = grid.cell_policy(data, {**cell, "algorithm": "rwdtp+iql"}, memo)
    critic, _ = grid.cell_policy(data, {"dataset_id": PENDULUM, "seed": 0, "algorithm": "iql"}, memo)
    assert isinstance(guided, CriticGuided) and guided.policy is tree and guided.critic is critic
    assert guided_seconds == pytest.approx(tree_seconds + 1.5)
    assert [(n, d.split("[")[0], steps, seconds) for n, d, steps, seconds in trained] == [("iql", PENDULUM, 200, 60)]  # one critic for both cells


def test_cli_filters_cells(store, tmp_path, capsys):
    out = tmp_path / "t.csv"
    code = main(["reproduce", "table1", "--seeds", "0", "--algorithm", "rcdtp", "--dataset", "no-such-robot",
                 "--out", str(out)])
    assert code == 2 and "no cells" in capsys.readouterr().err
    assert not out.exists()


def test_paper_table_is_joined_by_cell():
    frame = pd.DataFrame({"dataset_id": ["dtp/hopper/medium-v0"] * 2, "algorithm": ["rwdtp", "rcdtp"],
                          "seed": [0, 0], "score": [60.0, 70.0], "fit_seconds": [1.0, 2.0]})
    table = experiments.table1_with_paper(frame).set_index("algorithm")
    assert table.loc["rwdtp", "paper"] == 55.01 and table.loc["rcdtp", "paper"] == 61.52


def test_table1_rcdtp_starts_at_the_best_return_capped_at_the_expert(store, tmp_path, monkeypatch):
    data = load_dataset(PENDULUM, progress=False)
    best = float(data.episode_returns().max())
    assert experiments.capped_target(data) == min(best, data.ref_max_score)
    assert experiments.capped_target(data.with_rewards(data.rewards * 0 + 1e3)) == data.ref_max_score
    for cells in (experiments.table1_cells, experiments.adroit_cells):
        assert {c.get("target") for c in cells([0]) if c["algorithm"] == "rcdtp"} == {"capped"}

    targets = []
    monkeypatch.setattr(importlib.import_module("dtp_course.evaluation"), "evaluate", lambda policy, dataset, target_return=None, **kw:
                        targets.append(target_return) or SimpleNamespace(mean_return=0.0, returns=[0.0],
                                                                         mean_score=0.0, lengths=np.array([200])))
    cells = [{"dataset_id": PENDULUM, "algorithm": "rcdtp", "seed": 0, "n_estimators": 5, "max_depth": 3, **extra}
             for extra in ({}, {"target": "capped"})]
    frame = experiments.run_grid(cells, tmp_path / "grid.csv", progress=False)
    assert targets == [None, experiments.capped_target(data)] and len(frame) == 2
    assert "target" not in frame["settings"][1]  # the target is not a fit setting: both cells share one fit
    assert np.isnan(frame["start_target"][0]) and np.isclose(frame["start_target"][1], targets[1], atol=1e-3)  # the row says what was asked


def test_the_seeds_of_a_cell_evaluate_different_episodes():
    episodes = 10
    blocks = [set(range(grid.evaluation_seed(s, episodes), grid.evaluation_seed(s, episodes) + episodes))
              for s in range(5)]
    assert all(not (a & b) for i, a in enumerate(blocks) for b in blocks[i + 1:])
    assert grid.evaluation_seed(0, episodes) == 10_000  # seed 0 rows stay as they were


def test_held_out_protocol_rows_name_their_block_and_fit_and_fits_differ_by_data(store, tmp_path):
    cells = [{"dataset_id": PENDULUM, "algorithm": "rwdtp", "seed": 0, "n_estimators": 5, "max_depth": 3,
              "block": block, "fit": fit} for block in ("validation", "test") for fit in (0, 1, 2)]
    frame = experiments.run_grid(cells, tmp_path / "grid.csv", progress=False)
    assert list(frame["block"]) == ["validation"] * 3 + ["test"] * 3
    test = frame[frame["block"] == "test"]
    assert test["data_sha256"].nunique() == 3          # fit 0 the data, fits 1 and 2 two bootstrap resamples
    assert set(frame["first_env_seed"]) == {grid.BLOCKS["validation"][0], grid.BLOCKS["test"][0]}
    summary = experiments.tables.summarize_fits(frame)
    assert summary.loc[0, "fits"] == 3 and summary.loc[0, "episodes"] == 2   # quick mode: 2 test episodes
    with pytest.raises(InvalidInputError, match="unknown evaluation block"):
        grid.evaluation_plan({"seed": 0, "block": "train"})


def test_the_fit_summary_gives_each_scale_its_own_spread():
    frame = pd.DataFrame({"dataset_id": "d", "algorithm": "rwdtp", "block": "test", "fit": [0, 1, 2],
                          "score": [10.0, 20.0, 30.0], "score_d4rl": [1.0, 2.0, 6.0], "score_sem": 1.0,
                          "episodes": 50, "fit_seconds": 3.0})
    row = experiments.tables.summarize_fits(frame).iloc[0]
    assert (row["score"], row["score_std_over_fits"], row["fits"]) == (20.0, 10.0, 3)
    assert row["score_d4rl"] == 3.0 and np.isclose(row["score_d4rl_std_over_fits"], np.std([1, 2, 6], ddof=1), atol=0.01)


def _rows_of(grid_name):
    """A grid's cells as the rows a finished run writes (key, dataset_id, algorithm, block)."""
    with experiments.grid.committed_results():   # its cells follow the committed validation rows
        cells = experiments.grids.GRIDS[grid_name][0]((0, 1, 2))
    return pd.DataFrame([{"key": grid.row_key(c), "dataset_id": c["dataset_id"], "algorithm": c["algorithm"],
                          "block": c["block"]} for c in cells])


def test_planned_rows_drop_the_rows_of_settings_a_grid_no_longer_plays():
    rows = _rows_of("adroit-test")
    assert len(experiments.tables.planned_rows("adroit-test", rows)) == len(rows)
    replaced = rows.iloc[:2].assign(key=[json.dumps({**json.loads(k), "n_estimators": 7}, sort_keys=True)
                                         for k in rows["key"].iloc[:2]])   # a size the grid no longer plays
    kept = experiments.tables.planned_rows("adroit-test", pd.concat([rows, replaced], ignore_index=True))
    assert len(kept) == len(rows) and set(kept["key"]) == set(rows["key"])
    assert experiments.tables.planned_rows("adroit-test", rows.iloc[:0]).empty


def test_unfinished_names_the_cells_a_partial_grid_lacks():
    rows = _rows_of("adroit-test")
    assert experiments.tables.unfinished("adroit-test", rows) == {}
    assert experiments.tables.unfinished_note("adroit-test", rows) == ""
    first = rows.iloc[0]
    assert experiments.tables.unfinished("adroit-test", rows.drop(index=0)) == \
        {(first["dataset_id"], first["algorithm"]): (2, 3)}
    note = experiments.tables.unfinished_note("adroit-test", rows.drop(index=0).assign(block="validation"))
    assert ": 0 of 3" in note and note.startswith("`adroit-test` is still running")   # validation rows do not count


def test_unfinished_tells_cells_of_one_algorithm_apart_and_ignores_other_settings():
    rows = _rows_of("maze2d-test")
    bc_all = rows.index[rows["algorithm"].eq("bc") & rows["key"].str.contains('"top": 1.0')][0]
    other = rows.loc[[bc_all]].assign(key=rows.loc[bc_all, "key"].replace('"top": 1.0', '"top": 0.5'))
    partial = pd.concat([rows.drop(index=bc_all), other])      # one bc-100 fit missing, one stray bc-50 row
    (dataset_id, label), counts = next(iter(experiments.tables.unfinished("maze2d-test", partial).items()))
    assert (dataset_id, label, counts) == (rows.loc[bc_all, "dataset_id"], "bc (top 1.0)", (2, 3))


def _cell(score, sd, fits=3):
    return pd.Series({"score": score, "score_std_over_fits": sd, "fits": fits})


def test_a_difference_counts_only_beyond_two_standard_errors():
    se = np.hypot(3 / np.sqrt(3), 4 / np.sqrt(3))                     # 2.89: two of them are 5.77
    assert experiments.tables.beyond_noise(_cell(15.8, 3), _cell(10.0, 4))
    assert not experiments.tables.beyond_noise(_cell(15.7, 3), _cell(10.0, 4)) and 2 * se > 5.7
    assert not experiments.tables.beyond_noise(_cell(10.0, 4), _cell(15.8, 3))      # one-sided
    assert experiments.tables.beyond_noise(_cell(15.0, 3, fits=12), _cell(10.0, 4, fits=12))


def test_the_maze_support_plays_are_named_in_one_place_and_read_from_the_committed_results():
    from dtp_course.experiments.tables import maze2d_support_path, maze2d_support_plays

    assert maze2d_support_path("umaze").name == "maze2d_rcdtp_support.csv"
    assert maze2d_support_path("large", "test").name == "maze2d_rcdtp_support_test_large.csv"
    assert maze2d_support_path("umaze", "validation", "_k16").name == "maze2d_rcdtp_support_k16.csv"
    assert maze2d_support_path("large", agreement=True).name == "maze2d_rcdtp_support_agreement_large.csv"
    with pytest.raises(InvalidInputError, match="mazes"):
        maze2d_support_path("open")
    with pytest.raises(InvalidInputError, match="blocks"):
        maze2d_support_path("umaze", "train")
    plays = maze2d_support_plays("medium", "test")   # committed: lessons 05 and 14 read it in either mode
    assert set(plays["conditioning"]) == {"as the grid", "capped at the data", "return and clock capped"}
    assert set(plays["block"]) == {"test"} and plays["dataset_id"].str.contains("medium").all()


def test_a_bootstrap_resample_keeps_whole_episodes_and_is_seeded(store):
    data = load_dataset(PENDULUM, progress=False)
    a, b = grid.bootstrap_episodes(data, 1), grid.bootstrap_episodes(data, 1)
    np.testing.assert_array_equal(a.observations, b.observations)
    assert a.n_episodes == data.n_episodes and len(a) == len(data)      # pendulum episodes all last 200 steps
    assert grid.bootstrap_episodes(data, 0) is data
    assert not np.array_equal(a.observations, grid.bootstrap_episodes(data, 2).observations)


def test_scores_on_d4rls_scale_use_d4rls_references():
    from dtp_course.experiments import paper

    assert paper.d4rl_references("dtp/walker2d/expert-v0") == (1.63, 4592.3)
    assert paper.d4rl_references("dtp/maze2d/umaze-v0") == (23.85, 161.86)
    assert paper.d4rl_references("dtp/cartpole/medium-v0") is None
    np.testing.assert_allclose(paper.d4rl_score("dtp/walker2d/expert-v0", [1.63, 4592.3]), [0.0, 100.0])
    assert np.isnan(paper.d4rl_score("dtp/cartpole/medium-v0", [500.0])).all()
    # our walker "expert" of 688 is about 15 on D4RL's scale
    assert round(float(paper.d4rl_score("dtp/walker2d/expert-v0", [688.3])[0]), 1) == 15.0


def test_a_score_difference_converts_to_d4rls_scale_by_one_factor():
    from dtp_course.dataset import normalized_score
    from dtp_course.experiments import paper

    low, high = -20.0, 3300.0                                  # our references for a hopper set
    factor = paper.d4rl_points_per_point("dtp/hopper/medium-v1", low, high)
    a, b = np.array([500.0, 1200.0]), np.array([900.0, 3100.0])   # two policies' returns
    ours = normalized_score(b, low, high) - normalized_score(a, low, high)
    d4rl = paper.d4rl_score("dtp/hopper/medium-v1", b) - paper.d4rl_score("dtp/hopper/medium-v1", a)
    np.testing.assert_allclose(d4rl, factor * ours)
    assert factor != 1.0 and np.isnan(paper.d4rl_points_per_point("dtp/cartpole/medium-v0", low, high))


def test_dtp_bc_is_p_0_whatever_settings_its_cell_carries():
    from dtp_course.experiments import maze2d_cells

    for cell in maze2d_cells([0]):
        if cell["algorithm"] == "dtp-bc":
            assert cell_settings(cell)["p"] == 0.0 and cell["p"] != 0.0   # the cell carries RWDTP's p = 8


def test_row_keys_ignore_default_fit_and_numpy_integers():
    cell = {"dataset_id": PENDULUM, "algorithm": "rwdtp", "seed": 0}
    assert grid.row_key(cell) == grid.row_key({**cell, "fit": 0}) == grid.row_key({**cell, "seed": np.int64(0)})
    assert grid.row_key(cell) != grid.row_key({**cell, "fit": 1})


def test_stale_check_hashes_each_fit_on_its_own_data(store, tmp_path):
    cells = [{"dataset_id": PENDULUM, "algorithm": "rwdtp", "seed": 0, "n_estimators": 5, "max_depth": 3,
              "block": "test", "fit": fit} for fit in (0, 1)]
    out = tmp_path / "grid.csv"
    experiments.run_grid(cells, out, progress=False)
    assert len(experiments.run_grid(cells, out, progress=False)) == 2   # resumes: no row looks stale


def test_quantile_start_targets_read_the_data_alone():
    from dtp_course.experiments.grid import start_target

    class Data:
        ref_max_score = 1.0   # a reference the quantile rules must not use

        def episode_returns(self):
            return np.array([0.0, 10.0, 20.0, 30.0, 100.0])

    assert start_target(Data(), "q50") == 20.0 and start_target(Data(), "q100") == 100.0
    assert start_target(Data(), "q100+10") == 110.0 and start_target(Data(), "q0") == 0.0
    assert start_target(Data(), "x0.25") == 25.0 and start_target(Data(), "x1.2") == pytest.approx(120.0)
    for bad in ("q150", "q", "quantile", "q50+", "50", "x", "x-1", "0.5x"):
        with pytest.raises(InvalidInputError):
            start_target(Data(), bad)


def test_the_protocol_chooses_on_validation_rows_and_tests_three_fits():
    from dtp_course.errors import DTPError
    from dtp_course.experiments import protocol
    from dtp_course.experiments.grid import row_key

    cells = protocol.validation_cells(["dtp/hopper/expert-v1"])
    assert {c["block"] for c in cells} == {"validation"} and len(cells) == 8
    scores = {0: 50.0, 1: 70.0, 2: 70.0, 3: 10.0, 4: 20.0, 5: 90.0, 6: 30.0, 7: 90.0}  # ties go to the earlier
    rows = [{"key": row_key(c), "block": "validation", "score": str(scores[i])} for i, c in enumerate(cells)]
    rows.append({"key": "a test row", "block": "test", "score": "1000"})
    chosen = protocol.choose(rows, cells)
    assert chosen[("dtp/hopper/expert-v1", "rwdtp")] == {"gamma": 1.0, "p": 4.0}
    assert chosen[("dtp/hopper/expert-v1", "rcdtp")] == {"target": "q90"}
    tests = protocol.test_cells(chosen, fits=(0, 1, 2))
    assert {c["block"] for c in tests} == {"test"} and len(tests) == 9   # rwdtp, rcdtp, dtp-bc x 3 fits
    assert sorted(c["fit"] for c in tests if c["algorithm"] == "dtp-bc") == [0, 1, 2]
    assert all(c["gamma"] == 1.0 for c in tests if c["algorithm"] == "dtp-bc")
    with pytest.raises(DTPError, match="7 of 8 validation cells"):
        protocol.choose(rows[:1], cells)


def test_the_trees_size_stays_the_papers_unless_another_beats_it_beyond_the_noise():
    from dtp_course.errors import DTPError
    from dtp_course.experiments import protocol
    from dtp_course.experiments.grid import row_key

    data = "dtp/hopper/expert-v1"
    chosen = {(data, "rwdtp"): {"gamma": 1.0, "p": 4.0}, (data, "rcdtp"): {"target": "q90"}}
    stage1 = [c for c in protocol.validation_cells([data])
              if {k: c[k] for k in protocol.CHOICE_KEYS if k in c} == chosen[(data, c["algorithm"])]]
    cells = protocol.size_cells(chosen)
    assert len(cells) == 4 and {c["block"] for c in cells} == {"validation"} and {c["fit"] for c in cells} == {0}
    assert {row_key(c) for c in cells}.isdisjoint(row_key(c) for c in stage1)   # other fits than stage 1's
    assert all(cell_settings(c)["p"] == 4.0 for c in cells if c["algorithm"] == "rwdtp")
    small_rw, large_rw = (c for c in cells if c["algorithm"] == "rwdtp")
    small_rc, large_rc = (c for c in cells if c["algorithm"] == "rcdtp")
    assert cell_settings(small_rw)["n_estimators"] < 100 < cell_settings(large_rw)["n_estimators"]

    def rows(scores):   # {cell index: (score, se)}; 0, 1: stage 1's rwdtp and rcdtp
        everything = [*stage1, small_rw, large_rw, small_rc, large_rc]
        return [{"key": row_key(everything[i]), "block": "validation", "score": str(score), "score_sem": str(se)}
                for i, (score, se) in scores.items()]

    # RWDTP: the large size is higher but within 2 se of the difference (2 * hypot(3, 3) = 8.5): the paper's
    # stays. RCDTP: both beat it beyond the noise; the higher one wins.
    decided = protocol.choose_size(rows({0: (50.0, 3.0), 1: (40.0, 1.0), 2: (30.0, 3.0), 3: (58.0, 3.0),
                                         4: (50.0, 1.0), 5: (60.0, 1.0)}), chosen)
    assert decided[(data, "rwdtp")] == {"gamma": 1.0, "p": 4.0}
    assert decided[(data, "rcdtp")] == {"target": "q90", **protocol.SIZE_CANDIDATES["rcdtp"][1]}
    scores = protocol.size_scores(rows({0: (50.0, 3.0), 1: (40.0, 1.0), 2: (30.0, 3.0), 3: (58.0, 3.0),
                                        4: (50.0, 1.0), 5: (60.0, 1.0)}), chosen)
    assert [entry["size"] for entry in scores[(data, "rwdtp")]] == [{}, *protocol.SIZE_CANDIDATES["rwdtp"]]
    assert [(e["score"], e["score_sem"]) for e in scores[(data, "rcdtp")]] == [(40.0, 1.0), (50.0, 1.0), (60.0, 1.0)]
    decided = protocol.choose_size(rows({0: (50.0, 3.0), 1: (40.0, 1.0), 2: (30.0, 3.0), 3: (59.0, 3.0),
                                         4: (40.0, 1.0), 5: (40.0, 1.0)}), chosen)
    assert decided[(data, "rwdtp")] == {"gamma": 1.0, "p": 4.0, **protocol.SIZE_CANDIDATES["rwdtp"][1]}
    assert decided[(data, "rcdtp")] == {"target": "q90"}
    with pytest.raises(DTPError, match="table1-size-validation"):
        protocol.choose_size(rows({0: (50.0, 3.0), 1: (40.0, 1.0), 2: (30.0, 3.0)}), chosen)


def test_test_grid_refuses_to_start_before_its_validation_grid(tmp_path, monkeypatch):
    from dtp_course.errors import DTPError
    from dtp_course.experiments import grids

    monkeypatch.setattr("dtp_course.experiments.grid.results_dir", lambda: tmp_path)
    with pytest.raises(DTPError, match="table1-validation"):
        grids.table1_test_cells([0, 1, 2])
    with pytest.raises(DTPError, match="racecar-validation"):
        grids.racecar_cells([0, 1, 2])


def test_racecar_test_cells_test_the_chosen_settings_on_every_track(tmp_path, monkeypatch):
    from dtp_course.envs.tracks import TRACK_NAMES
    from dtp_course.experiments import grids
    from dtp_course.experiments.grid import row_key

    monkeypatch.setattr("dtp_course.experiments.grid.results_dir", lambda: tmp_path)
    cells = grids.racecar_validation_cells()
    assert {c["block"] for c in cells} == {"validation"} and not any("track" in c for c in cells)
    scores = {row_key(c): 10.0 for c in cells}
    best_rcdtp = next(c for c in cells if c.get("target") == "q100+10")
    scores[row_key(best_rcdtp)] = 99.0
    grid.write_rows(tmp_path / "racecar_validation.csv",
                    [{"key": k, "block": "validation", "score": v} for k, v in scores.items()])
    tests = grids.racecar_cells([0, 1, 2])
    assert len(tests) == 4 * 3 * len(TRACK_NAMES)  # rwdtp, rcdtp, dtp-bc, dt x fits x tracks
    assert {c["track"] for c in tests} == set(TRACK_NAMES) and {c["block"] for c in tests} == {"test"}
    assert {c["target"] for c in tests if c["algorithm"] == "rcdtp"} == {"q100+10"}
    assert {c["p"] for c in tests if c["algorithm"] == "rwdtp"} == {1.0}   # ties go to the earlier candidate
    assert cell_settings(next(c for c in tests if c["algorithm"] == "dtp-bc"))["p"] == 0.0


@pytest.mark.parametrize("name", ["kitchen", "adroit", "maze2d"])
def test_domain_protocol_grids_choose_on_validation_then_test_three_fits(name, tmp_path, monkeypatch):
    from dtp_course.errors import DTPError
    from dtp_course.experiments import grids
    from dtp_course.experiments.grid import row_key

    monkeypatch.setattr("dtp_course.experiments.grid.results_dir", lambda: tmp_path)
    validation, test = grids.GRIDS[f"{name}-validation"][0], grids.GRIDS[f"{name}-test"][0]
    with pytest.raises(DTPError, match=f"{name}-validation"):
        test([0, 1, 2])
    cells = validation()
    assert {c["block"] for c in cells} == {"validation"} and "dtp/pen/expert-v0" not in {c["dataset_id"] for c in cells}
    if name == "adroit":   # the pen's set that means something: its SAC actor's (pen-v0's controller only holds it)
        assert "dtp/pen/expert-v1" in {c["dataset_id"] for c in cells}
    rwdtp = [c for c in cells if c["algorithm"] == "rwdtp"]
    assert all(cell_settings(c)["gamma"] == 1.0 for c in rwdtp) or name == "maze2d"
    if name == "adroit":
        assert {cell_settings(c)["n_estimators"] for c in rwdtp} == {50} and {c["p"] for c in rwdtp} == {0.0, 1.0, 4.0}
        assert {cell_settings(c)["n_estimators"] for c in cells if c["algorithm"] == "rcdtp"} == {300}
    last = {(c["dataset_id"], c["algorithm"]): c for c in cells}  # make each group's last candidate the best
    rows = [{"key": row_key(c), "block": "validation", "score": 99.0 if last[(c["dataset_id"], c["algorithm"])] is c
             else 1.0} for c in cells]
    grid.write_rows(tmp_path / f"{name}_validation.csv", rows)
    tests = test([0, 1, 2])
    datasets = {c["dataset_id"] for c in cells}
    neural = [c for c in tests if Algorithm.parse(c["algorithm"]).neural]
    assert len(tests) - len(neural) == len(datasets) * 3 * 3       # rwdtp, rcdtp, dtp-bc x 3 fits
    assert {c["p"] for c in tests if c["algorithm"] == "rwdtp"} == {last_rwdtp["p"] for last_rwdtp in
                                                                     [c for c in last.values() if c["algorithm"] == "rwdtp"]}
    assert {c["target"] for c in tests if c["algorithm"] == "rcdtp"} == {"q100+400" if name == "maze2d" else "q100+10"}
    if name == "maze2d":   # %BC on the top 10 % and all, and DT, 3 fits each per maze; all on the test block
        assert sorted((c["algorithm"], c.get("top")) for c in neural if "umaze" in c["dataset_id"]) == \
            sorted([("bc", 0.1), ("bc", 1.0), ("dt", None)] * 3)
        assert {c["block"] for c in neural} == {"test"}
    assert all(cell_settings(c)["p"] == 0.0 for c in tests if c["algorithm"] == "dtp-bc")


def test_a_track_cell_is_evaluated_on_its_track():
    from dtp_course.envs import RACECAR_ID

    class Data:
        env_id = RACECAR_ID

    make_env = grid.evaluation_env(Data(), {"track": "oval"})
    env = make_env()
    assert env.unwrapped.track.name == "oval"
    env.close()
    assert grid.evaluation_env(Data(), {}) is not None and grid.evaluation_env(Data(), {"track": ""}).__class__ is Data
    with pytest.raises(InvalidInputError, match="unknown track"):
        grid.evaluation_env(Data(), {"track": "monza"})
    assert grid.gym_time_limit(RACECAR_ID) == 500 and grid.gym_time_limit("no/SuchEnv-v0") is None


def test_an_episode_steps_cell_is_evaluated_on_episodes_of_that_length():
    from dtp_course.envs import HOVER_ID

    class Data:
        env_id = HOVER_ID

    env = grid.evaluation_env(Data(), {"episode_steps": 17})()
    assert env.spec.max_episode_steps == 17
    env.reset(seed=0)
    steps = next(t for t in range(1, 100) if any(env.step(env.action_space.sample())[2:4]))
    env.close()
    assert steps <= 17
    for bad in (0, -3, 2.5, "280"):
        with pytest.raises(InvalidInputError, match="episode_steps"):
            grid.evaluation_env(Data(), {"episode_steps": bad})
    assert "episode_steps" in grid.row_key({"dataset_id": "d", "algorithm": "rwdtp", "seed": 0, "episode_steps": 280})
    assert "episode_steps" not in grid.cell_overrides({"episode_steps": 280})  # names the cell; not a fit setting


def test_a_neural_cell_validates_while_training_keeps_its_model_and_reads_it_back(store, monkeypatch):
    pytest.importorskip("d3rlpy")
    from dtp_course import baselines

    cell = {"dataset_id": PENDULUM, "algorithm": "bc", "seed": 0}
    settings_used = cell_settings(cell)
    assert settings_used["validate_every"] and settings_used["patience"]     # the budget validates
    row = grid.run_cell(cell)
    curve = json.loads(row["curve"])
    assert curve and all(point["step"] % settings_used["validate_every"] == 0 for point in curve)
    assert row["stopped"] in ("steps", "seconds", "plateau") and 0 < row["gradient_steps"] <= settings_used["steps"]
    assert row["best_step"] in [point["step"] for point in curve]

    calls = []
    monkeypatch.setattr(baselines, "train_baseline", lambda *a, **k: calls.append(a))
    again = grid.run_cell(cell)                                              # the kept model, not a new run
    assert calls == [] and again["fit_seconds"] == row["fit_seconds"] and again["curve"] == row["curve"]


def test_describe_datasets_gives_the_card_columns(line_dataset, tmp_path, capsys):
    import dataclasses

    data = dataclasses.replace(line_dataset, dataset_id="dtp/hopper/line-v1", ref_min_score=0.0, ref_max_score=25.0)
    row = experiments.describe_datasets([data]).iloc[0]
    returns = np.sort(data.episode_returns())  # 20 episodes return 25, 20 return 0
    assert row["steps"] == len(data) and row["episodes"] == 40
    assert row["return_mean"] == returns.mean() == 12.5 and row["return_max"] == 25.0
    assert row["return_top10_mean"] == returns[-4:].mean() == 25.0
    assert row["score"] == 50.0
    low, high = experiments.paper.d4rl_references("dtp/hopper/medium-v1")
    assert np.isclose(row["score_d4rl"], 100 * (12.5 - low) / (high - low))   # hopper's D4RL references


def test_return_conditioning_grid_sweeps_targets_on_the_test_block_with_three_fits():
    from dtp_course.experiments import grids
    from dtp_course.experiments.grid import row_key, start_target

    cells = grids.return_conditioning_cells((0, 1, 2))
    assert {c["block"] for c in cells} == {"test"} and len({row_key(c) for c in cells}) == len(cells)
    rcdtp = [c for c in cells if c["algorithm"] == "rcdtp"]
    dt = [c for c in cells if c["algorithm"] == "dt"]
    assert {c["dataset_id"] for c in dt} == {"dtp/hopper/medium-replay-v1"}
    for group, sweep in ((rcdtp, grids.RETURN_SWEEP), (dt, grids.DT_SWEEP)):
        for dataset_id in {c["dataset_id"] for c in group}:
            per_fit = {fit: sorted(c["target"] for c in group if c["dataset_id"] == dataset_id and c["fit"] == fit)
                       for fit in (0, 1, 2)}
            assert all(targets == sorted(sweep) for targets in per_fit.values())

    class Data:
        def episode_returns(self):
            return np.array([10.0, 40.0])

    assert [start_target(Data(), t) for t in grids.RETURN_SWEEP] == pytest.approx([4.0, 10.0, 20.0, 30.0, 40.0, 50.0])


def test_iql_test_grid_guides_the_validated_trees_on_the_six_non_expert_sets(tmp_path, monkeypatch):
    from dtp_course.errors import DTPError
    from dtp_course.experiments import grids
    from dtp_course.experiments.grid import row_key

    monkeypatch.setattr("dtp_course.experiments.grid.results_dir", lambda: tmp_path)
    with pytest.raises(DTPError, match="table1-validation"):
        grids.iql_test_cells([0, 1, 2])
    validation = grids.table1_validation_cells()
    winner = _winners(validation)
    _write_both_validation_stages(tmp_path, winner, validation)   # the paper's K and D stay everywhere
    monkeypatch.setattr("dtp_course.experiments.settings.pick", lambda full, quick: full)   # the full budget
    cells = grids.iql_test_cells([0, 1, 2])
    assert len(cells) == 6 * 3 * 5 and {c["block"] for c in cells} == {"test"}
    assert {c["dataset_id"].rsplit("/", 1)[1] for c in cells} == {"medium-v1", "medium-replay-v1"}
    for tree in ("rwdtp", "rcdtp"):
        alone = {(c["dataset_id"], c["fit"]): cell_settings(c) for c in cells if c["algorithm"] == tree}
        guided = [c for c in cells if c["algorithm"] == f"{tree}+iql"]
        assert guided and all({k: v for k, v in cell_settings(c).items() if k in alone[(c["dataset_id"], c["fit"])]}
                              == alone[(c["dataset_id"], c["fit"])] for c in guided)   # the same tree, plus a critic
    for c in cells:
        tree = c["algorithm"].split("+")[0]
        if tree in ("rwdtp", "rcdtp"):
            won = winner[(c["dataset_id"], tree)]
            assert all(c[k] == won[k] for k in ("gamma", "p", "target") if k in won)   # the validated setting
    budget = experiments.settings.IQL_TEST_BUDGET
    assert budget.steps * 0.025 * 4 <= budget.seconds   # the steps bind (40 steps/s here), even at a quarter speed
    critics = [c for c in cells if "iql" in c["algorithm"]]
    assert critics and all((c["steps"], c["seconds"]) == (budget.steps, budget.seconds) for c in critics)
    # the control: every guided cell once more with one sample; nothing else differs, so it reads back the same
    # tree and the same critic (whose key is the data, the seed and the budget)
    guided = {(c["dataset_id"], c["algorithm"], c["fit"]): cell_settings(c) for c in cells if "+iql" in c["algorithm"]}
    noise = grids.iql_noise_test_cells([0, 1, 2])
    assert len(noise) == len(guided) == 6 * 3 * 2 and len({row_key(c) for c in noise}) == len(noise)
    for c in noise:
        settings, twin = cell_settings(c), guided[(c["dataset_id"], c["algorithm"], c["fit"])]
        assert settings["n_samples"] == 1 < twin["n_samples"]
        without = [{k: v for k, v in both.items() if k != "n_samples"} for both in (settings, twin)]
        assert without[0] == without[1]


def test_v1_sweep_and_delayed_grids_are_on_the_test_block_with_three_fits(tmp_path, monkeypatch):
    from dtp_course.errors import DTPError
    from dtp_course.experiments import grids
    from dtp_course.experiments.grid import row_key

    for cells, size in ((grids.p_sweep_test_cells(), 4 * 5 * 3), (grids.trees_test_cells(), 16 * 3)):
        assert len(cells) == size == len({row_key(c) for c in cells}) and {c["block"] for c in cells} == {"test"}
        assert all(c["dataset_id"].startswith("dtp/walker2d/") and c["dataset_id"].endswith("-v1") for c in cells)
        assert {c["fit"] for c in cells} == {0, 1, 2}
    monkeypatch.setattr("dtp_course.experiments.grid.results_dir", lambda: tmp_path)
    with pytest.raises(DTPError, match="table1-validation"):
        grids.delayed_test_cells()
    validation = grids.table1_validation_cells()
    winner = _winners(validation)
    _write_both_validation_stages(tmp_path, winner, validation)   # the paper's K and D stay everywhere
    cells = grids.delayed_test_cells()
    assert len(cells) == 4 * 3 * 2 * 3 and {c["dataset_id"].split("/")[1] for c in cells} == {"hopper"}
    assert {(c["rewards"], c["fit"]) for c in cells} == {(r, f) for r in ("original", "delayed") for f in (0, 1, 2)}
    for c in cells:
        rwdtp, rcdtp = winner[(c["dataset_id"], "rwdtp")], winner[(c["dataset_id"], "rcdtp")]
        if c["algorithm"] == "rwdtp":
            assert (c["gamma"], c["p"]) == (rwdtp["gamma"], rwdtp["p"])
        elif c["algorithm"] == "dtp-bc":
            assert c["gamma"] == rwdtp["gamma"] and "p" not in c      # DTP-BC at RWDTP's chosen gamma
        else:
            assert c["target"] == rcdtp["target"]
    assert len({(c["gamma"], c["p"]) for c in cells if c["algorithm"] == "rwdtp"}) > 1   # winners differ by data


def _write_both_validation_stages(tmp_path, winner, validation, size_wins=()):
    """``table1_validation.csv`` with each group's ``winner`` at 50 (± 1) and the rest at 1, then
    ``table1_size_validation.csv`` with every candidate size at 1, except the (dataset, algorithm, index of
    ``SIZE_CANDIDATES``) in ``size_wins`` at 60 (± 1): beyond the noise of the paper's 50."""
    from dtp_course.experiments import grids, protocol
    from dtp_course.experiments.grid import row_key

    grid.write_rows(tmp_path / "table1_validation.csv",
                    [{"key": row_key(c), "block": "validation", "score_sem": 1.0,
                      "score": 50.0 if winner[(c["dataset_id"], c["algorithm"])] is c else 1.0} for c in validation])
    sizes = grids.table1_size_validation_cells()
    rows = []
    for c in sizes:
        index = [s["n_estimators"] for s in protocol.SIZE_CANDIDATES[c["algorithm"]]].index(c["n_estimators"])
        rows.append({"key": row_key(c), "block": "validation", "score_sem": 1.0,
                     "score": 60.0 if (c["dataset_id"], c["algorithm"], index) in size_wins else 1.0})
    grid.write_rows(tmp_path / "table1_size_validation.csv", rows)


def test_table1_test_plays_the_size_stage_2_chose_and_the_papers_elsewhere(tmp_path, monkeypatch):
    from dtp_course.errors import DTPError
    from dtp_course.experiments import grids, protocol
    from dtp_course.experiments.grid import row_key

    monkeypatch.setattr("dtp_course.experiments.grid.results_dir", lambda: tmp_path)
    validation = grids.table1_validation_cells()
    winner = _winners(validation)
    grid.write_rows(tmp_path / "table1_validation.csv",
                    [{"key": row_key(c), "block": "validation", "score": 1.0} for c in validation])
    with pytest.raises(DTPError, match="table1-size-validation"):   # stage 1 alone is not enough
        grids.table1_test_cells([0, 1, 2])
    wins = {("dtp/hopper/medium-v1", "rcdtp", 1), ("dtp/walker2d/expert-v1", "rwdtp", 0)}
    _write_both_validation_stages(tmp_path, winner, validation, size_wins=wins)
    cells = grids.table1_test_cells([0, 1, 2])
    assert len(cells) == 12 * 3 * 3 and {c["block"] for c in cells} == {"test"}
    for c in cells:
        tree = "rwdtp" if c["algorithm"] == "dtp-bc" else c["algorithm"]   # DTP-BC: RWDTP's size, p = 0
        won = winner[(c["dataset_id"], tree)]
        keys = ("gamma",) if c["algorithm"] == "dtp-bc" else ("gamma", "p", "target")
        assert all(c[k] == won[k] for k in keys if k in won)   # stage 1's setting, kept
        size = {k: cell_settings(c)[k] for k in ("n_estimators", "max_depth")}
        index = next((i for d, a, i in wins if (d, a) == (c["dataset_id"], tree)), None)
        default = experiments.settings.LOCOMOTION.tree(tree)
        assert size == (protocol.SIZE_CANDIDATES[tree][index] if index is not None
                        else {k: default[k] for k in ("n_estimators", "max_depth")})


def _winners(validation):
    """A different winning candidate per dataset (the i-th dataset's i-th candidate, cyclically)."""
    groups = {}
    for c in validation:
        groups.setdefault((c["dataset_id"], c["algorithm"]), []).append(c)
    datasets = sorted({d for d, _ in groups})
    return {(d, a): group[datasets.index(d) % len(group)] for (d, a), group in groups.items()}


def test_reproduce_status_counts_cells_and_runs_nothing(tmp_path, monkeypatch, capsys):
    from dtp_course.experiments.grid import row_key, write_rows

    cells = [{"dataset_id": PENDULUM, "algorithm": algorithm, "seed": seed}
             for algorithm in ("rwdtp", "rcdtp") for seed in (0, 1)]
    monkeypatch.setitem(experiments.GRIDS, "table1", (lambda seeds: [c for c in cells if c["seed"] in seeds], "t.csv"))
    monkeypatch.setattr(grid, "run_cell", lambda *a, **k: pytest.fail("--status must not run a cell"))
    out = tmp_path / "grid.csv"
    write_rows(out, [{"key": row_key(cells[0]), **cells[0], "fit_seconds": 12.0, "score": 1.0}])
    before = out.read_bytes()
    assert main(["reproduce", "table1", "--seeds", "0", "1", "--out", str(out), "--status"]) == 0
    printed = capsys.readouterr().out
    assert "1 of 4 cells done, 3 left" in printed and "median fit 12 s" in printed
    lines = {tuple(line.split()[1:]) for line in printed.splitlines()[1:3]}
    assert lines == {("rwdtp", "1", "2", "1"), ("rcdtp", "0", "2", "2")}          # done, cells, left
    assert out.read_bytes() == before
    bare = tmp_path / "bare.csv"                                     # rows without a fit_seconds column
    write_rows(bare, [{"key": row_key(cells[0]), **cells[0], "score": 1.0}])
    assert main(["reproduce", "table1", "--seeds", "0", "--out", str(bare), "--status"]) == 0
    printed = capsys.readouterr().out
    assert "1 of 2 cells done, 1 left" in printed and "median" not in printed and "nan" not in printed
    ro = tmp_path / "nothing-here" / "grid.csv"                      # --status makes no folder, writes nothing
    assert main(["reproduce", "table1", "--seeds", "0", "--out", str(ro), "--status"]) == 0
    assert not ro.parent.exists()
