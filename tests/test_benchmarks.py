"""The benchmark scripts run and print their rates (tiny sizes; the numbers themselves are the scripts' job)."""

import importlib.util
import re
from pathlib import Path

import numpy as np
import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


def _load(name):
    spec = importlib.util.spec_from_file_location(name, BENCHMARKS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_generation_speed_prints_three_positive_rates_for_a_maze(capsys):
    _load("generation_speed").main(["--steps", "200", "--robots", "--mazes", "umaze"])
    row = [line for line in capsys.readouterr().out.splitlines() if line.startswith("maze2d umaze")]
    assert len(row) == 1, "one row per maze"
    rates = [float(value.replace(",", "")) for value in re.findall(r"\s([\d,]+)\s", row[0])[:3]]
    assert len(rates) == 3 and all(rate > 0 for rate in rates), row[0]
    assert rates[0] > rates[2], "the stream (env + planner) cannot outrun the physics alone"


def test_evaluation_overhead_scores_the_episodes_it_times_on_both_scales():
    from gymnasium import spaces

    from dtp_course import RWDTP, OfflineDataset, evaluate, speed
    from dtp_course.experiments import paper

    rng = np.random.default_rng(0)
    n = 400
    data = OfflineDataset.from_arrays(
        rng.normal(size=(n, 11)).astype(np.float32), rng.uniform(-1, 1, (n, 3)).astype(np.float32),
        np.ones(n), np.arange(n) % 50 == 0, spaces.Box(-1.0, 1.0, (3,), np.float32),
        env_id="Hopper-v5", dataset_id="dtp/hopper/toy-v1", ref_min_score=-20.0, ref_max_score=3300.0)
    policy = RWDTP(n_estimators=2, max_depth=2, seed=0, verbose=False).fit(data)
    overhead = speed.evaluation_overhead(policy, data, episodes=2, seed=5)
    result = evaluate(policy, data, episodes=2, seed=5, progress=False)
    assert overhead["ratio"] > 0 and overhead["vector_steps"] > 0
    assert np.isclose(overhead["score"], result.mean_score)
    assert np.isclose(overhead["score_d4rl"], paper.d4rl_score(data.dataset_id, result.returns).mean())
    assert not np.isclose(overhead["score_d4rl"], overhead["score"])


def test_a_resumed_speed_run_skips_the_methods_and_fits_it_has(tmp_path):
    import pandas as pd

    pairs_left = _load("speed").pairs_left
    out = tmp_path / "speed.csv"
    names, fits = ["rwdtp", "bc"], [0, 1, 2]
    assert pairs_left(out, "A", names, fits) == [(n, f) for n in names for f in fits]   # no CSV yet
    pd.DataFrame({"run": ["A", "A", "B"], "algorithm": ["rwdtp", "bc", "bc"], "fit": [0, 2, 1]}).to_csv(out, index=False)
    assert pairs_left(out, "A", names, fits) == [("rwdtp", 1), ("rwdtp", 2), ("bc", 0), ("bc", 1)]
    assert pairs_left(out, "B", names, fits) == [("rwdtp", 0), ("rwdtp", 1), ("rwdtp", 2), ("bc", 0), ("bc", 2)]
    assert len(pairs_left(out, "C", names, fits)) == 6                                  # a new run does all


def _add_speed_rows(add_row, start, out, algorithm, count):
    start.wait()                      # both halves begin adding together
    for fit in range(count):
        add_row(out, {"run": "A", "algorithm": algorithm, "fit": fit, "score": float(fit)})


def test_two_halves_of_a_speed_run_can_add_rows_to_one_csv_at_once(tmp_path):
    # two processes read-add-write the same CSV 150 times each; without the lock rows are lost (or a read fails)
    import multiprocessing

    import pandas as pd

    out = tmp_path / "speed.csv"
    context = multiprocessing.get_context("fork")
    add_row, start = _load("speed").add_row, context.Barrier(2)   # loaded before the fork: no import races the adds
    halves = [context.Process(target=_add_speed_rows, args=(add_row, start, out, name, 150))
              for name in ("rwdtp", "cql")]
    for half in halves:
        half.start()
    for half in halves:
        half.join(120)
    assert [half.exitcode for half in halves] == [0, 0]
    rows = pd.read_csv(out)
    assert len(rows) == 300 and rows.groupby("algorithm")["fit"].nunique().to_dict() == {"cql": 150, "rwdtp": 150}
    assert not list(tmp_path.glob(".speed.csv.*.tmp")), "no temporary file is left behind"


def test_a_speed_run_summary_averages_its_fits_and_ignores_other_runs():
    import pandas as pd

    from dtp_course import speed

    def row(run, algorithm, fit, score, sem, seconds):
        return {"run": run, "algorithm": algorithm, "fit": fit, "score": score, "score_sem": sem,
                "score_d4rl": score + 1, "score_d4rl_sem": sem, "fit_seconds": seconds, "act_us": seconds / 10,
                "budget": "b", "machine": "m", "stopped": "plateau" if fit else "seconds"}

    rows = pd.DataFrame([row("20261201-000000", "rwdtp", 0, 10.0, 1.0, 99.0),        # an older run: ignored
                         row("20261224-050000", "bc", 0, 50.0, 2.0, 300.0),
                         row("20261224-050000", "bc", 1, 54.0, 2.0, 500.0),
                         row("20261224-050000", "rwdtp", 0, 90.0, 1.5, 40.0)])
    run, table = speed.summarize_run(rows)
    assert run == "20261224-050000" and list(table.index) == ["rwdtp", "bc"]      # the latest; METHODS order
    assert table.loc["bc", "score"] == 52.0 and table.loc["bc", "fits"] == 2
    assert np.isclose(table.loc["bc", "score se"], np.std([50.0, 54.0], ddof=1) / np.sqrt(2))   # over fits
    assert table.loc["rwdtp", "score se"] == 1.5                                           # one fit: its own se
    assert table.loc["bc", "fit / RWDTP"] == 10.0
    assert table.loc["bc", "stopped"] == "plateau (1 of 2 fits), seconds (1 of 2 fits)"
    assert table.loc["bc", "fits out of time"] == 1 and table.loc["rwdtp", "stopped"] == "seconds"
    assert speed.summarize_run(rows, "20261201-000000")[1].loc["rwdtp", "score"] == 10.0
    with pytest.raises(ValueError, match="no rows"):
        speed.summarize_run(rows, "19990101-000000")
