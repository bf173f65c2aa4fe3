"""Grids on a Dask LocalCluster: the same rows as in-process, each row once even when a worker dies."""

import os
import signal

import pandas as pd
import pytest

from dtp_course import experiments
from dtp_course.cli import main
from dtp_course.errors import DTPError

distributed = pytest.importorskip("distributed")

PENDULUM = "dtp/pendulum/medium-v0"
CARTPOLE = "dtp/cartpole/medium-v0"
TIMING = ["fit_seconds", "machine", "threads", "date"]


def tiny_cells(n_seeds=2):
    return [{"dataset_id": data, "algorithm": algorithm, "seed": seed, "n_estimators": 5, "max_depth": 3}
            for data in (PENDULUM, CARTPOLE) for algorithm in ("rwdtp", "dtp-bc") for seed in range(n_seeds)]


@pytest.fixture
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                                  silence_logs=40) as cluster, distributed.Client(cluster) as client:
        yield client


def _rows(path):
    return pd.read_csv(path).drop(columns=TIMING).sort_values("key").reset_index(drop=True)


def test_cluster_rows_equal_in_process_rows(tmp_path, monkeypatch):
    cells = tiny_cells()
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "here" / "minari"))
    experiments.run_grid(cells, tmp_path / "here.csv", progress=False)
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "cluster" / "minari"))  # own datasets and fits
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=":0",
                                  silence_logs=40) as cluster, distributed.Client(cluster) as client:
        experiments.run_grid(cells, tmp_path / "cluster.csv", progress=False, client=client)
    pd.testing.assert_frame_equal(_rows(tmp_path / "here.csv"), _rows(tmp_path / "cluster.csv"))


def test_a_killed_worker_loses_no_row_and_doubles_none(store, tmp_path):
    cells = tiny_cells(n_seeds=4)
    out = tmp_path / "grid.csv"
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=":0",
                                  silence_logs=40) as cluster, distributed.Client(cluster) as client:
        rows = experiments.grid.read_rows(out)
        results = experiments.distributed.run_on_cluster(client, cells)
        first = next(results)
        victim = next(iter(client.run(os.getpid).values()))
        os.kill(victim, signal.SIGKILL)   # a worker dies in the middle of the grid
        rows = [first, *results]
        experiments.grid.write_rows(out, rows)
    keys = [row["key"] for row in rows]
    assert len(keys) == len(set(keys)) == len(cells)
    # and a re-run finds nothing to do
    frame = experiments.run_grid(cells, out, progress=False)
    assert len(frame) == len(cells)


def test_cli_workers_flag_runs_the_grid(store, tmp_path, capsys, monkeypatch):
    import dtp_course.cli

    monkeypatch.setattr(experiments.grids, "GRIDS", {**experiments.grids.GRIDS,
                                                     "tiny": (lambda seeds: tiny_cells(len(seeds)), "tiny.csv")})
    monkeypatch.setattr(dtp_course.cli, "GRID_NAMES", (*dtp_course.cli.GRID_NAMES, "tiny"))
    out = tmp_path / "tiny.csv"
    assert main(["reproduce", "tiny", "--seeds", "0", "--workers", "2", "--out", str(out)]) == 0
    assert len(pd.read_csv(out)) == 4
    assert "dashboard" in capsys.readouterr().out


def test_a_scheduler_that_does_not_answer_is_one_line(store, capsys, monkeypatch):
    with pytest.raises(DTPError, match="no Dask scheduler answers"):
        experiments.distributed.connect("tcp://127.0.0.1:1", timeout=2)
    monkeypatch.setattr(experiments.distributed, "CONNECT_TIMEOUT", 2)   # the CLI's wait, shortened
    assert main(["reproduce", "table1", "--seeds", "0", "--dataset", "hopper/medium-v0", "--algorithm", "rwdtp",
                 "--scheduler", "tcp://127.0.0.1:1", "--out", str(store.parent / "t.csv")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("dtp-course: error: no Dask scheduler answers")
