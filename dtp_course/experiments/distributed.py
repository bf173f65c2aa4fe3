"""Grids on a Dask cluster (``distributed``): the same cells and rows as in-process, run as tasks.

    from distributed import Client, LocalCluster
    from dtp_course.experiments import run_grid, table1_cells
    with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
        run_grid(table1_cells([0, 1, 2]), "results/table1.csv", client=client)

or from the command line, ``dtp-course reproduce table1 --workers 2`` (a
``LocalCluster`` of single-threaded worker processes) or ``--scheduler
tcp://host:8786`` (an existing cluster).

* Each dataset the cells need is made once, by a task the cells depend on.
* Each cell is one task, except cells that share an IQL critic (same dataset,
  rewards and seed), which run as one task so the critic is trained once.
* Rows come back to the client, which alone writes the CSV
  (:func:`dtp_course.experiments.grid.run_grid`), so rows are never torn or
  doubled. A worker that dies loses only the tasks it was running; the
  scheduler runs them again elsewhere.
* A fit uses as many threads as its worker has (XGBoost ``n_jobs``, torch),
  so two single-threaded workers on two cores do not oversubscribe.
* Workers read and write the same dataset store and fit cache as the client:
  on a real cluster, ``MINARI_DATASETS_PATH`` must name shared storage.
"""

import os

from ..errors import DTPError
from .grid import Algorithm, FitMemo, run_cell

__all__ = ["run_on_cluster", "local_cluster", "connect"]


def local_cluster(n_workers):
    """A ``LocalCluster`` of ``n_workers`` single-threaded worker processes on this machine."""
    from distributed import LocalCluster

    if not (isinstance(n_workers, int) and n_workers >= 1):
        raise DTPError(f"--workers must be a positive integer (got {n_workers!r})")
    return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                        silence_logs=40)


CONNECT_TIMEOUT = 10  # seconds to wait for a scheduler that does not answer


def connect(address, timeout=None):
    """A ``Client`` of the scheduler at ``address``; a scheduler that does not answer within ``timeout`` seconds
    (default ``CONNECT_TIMEOUT``) is a DTPError."""
    from distributed import Client

    timeout = CONNECT_TIMEOUT if timeout is None else timeout
    try:
        return Client(address, timeout=f"{timeout}s")
    except (OSError, TimeoutError, ValueError) as error:
        raise DTPError(f"no Dask scheduler answers at {address!r} ({type(error).__name__}: {error}); "
                       "start one with `dask scheduler`, or use --workers N for a local cluster") from None


def _threads():
    try:
        from distributed import get_worker

        return get_worker().state.nthreads
    except (ImportError, ValueError, AttributeError):
        return os.cpu_count()


def _make_dataset(dataset_id):
    from ..store import load_dataset

    load_dataset(dataset_id, progress=False)  # makes it if missing (the store's lock lets one maker at a time)
    return dataset_id


def _run_cells(cells, *made):
    """Run ``cells`` (which share their data and critic) on this worker with its threads; their rows."""
    threads = _threads()
    os.environ["OMP_NUM_THREADS"] = str(threads)
    try:
        import torch

        torch.set_num_threads(threads)
    except ImportError:
        pass
    memo, datasets = FitMemo(), {}
    return [run_cell(cell, datasets, memo, n_jobs=threads) for cell in cells]


def _tasks(cells):
    """Cells grouped into tasks: one per cell, but cells that share an IQL critic together."""
    groups, order = {}, []
    for index, cell in enumerate(cells):
        algorithm = Algorithm.parse(cell["algorithm"])
        if algorithm.critic or algorithm.neural == "iql":
            key = ("iql", cell["dataset_id"], cell.get("rewards", "original"), cell["seed"], cell.get("fit", 0),
                   cell.get("block"))
        else:
            key = ("cell", index)
        if key not in groups:
            groups[key] = []
            order.append(key)
        groups[key].append(cell)
    return [groups[key] for key in order]


def run_on_cluster(client, cells):
    """Run ``cells`` on ``client``'s cluster; yield their rows as the tasks finish (each row once)."""
    from distributed import as_completed

    made = {dataset_id: client.submit(_make_dataset, dataset_id, pure=False)
            for dataset_id in dict.fromkeys(cell["dataset_id"] for cell in cells)}
    futures = [client.submit(_run_cells, group, made[group[0]["dataset_id"]], pure=False)
               for group in _tasks(cells)]
    failed = []
    try:
        for future in as_completed(futures):
            if future.status == "error":   # one cell's error must not drop the rows of the others
                failed.append(future)
                continue
            rows = future.result()
            future.release()
            yield from rows
    finally:
        client.cancel([f for f in futures if not f.done()])
    if failed:
        error = failed[0].exception()
        raise DTPError(f"{len(failed)} of {len(futures)} grid tasks failed; the others' rows are written. "
                       f"First error: {type(error).__name__}: {error}") from error
