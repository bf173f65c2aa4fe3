"""Cells per hour of one small grid in-process, and on Dask LocalClusters of 1 and 2 single-thread workers.

    python benchmarks/dask_grid.py [--seeds 4]

The grid: RWDTP and DTP-BC (K = ``--trees``, D = ``--depth``) on the CartPole and Pendulum medium sets, ``--seeds`` seeds each,
each run into a fresh CSV and a fresh fit cache, so every configuration fits every cell. Datasets are made once
before the timings.
"""

import argparse
import os
import tempfile
import time
from pathlib import Path


def cells(seeds, trees=20, depth=6):
    return [{"dataset_id": data, "algorithm": algorithm, "seed": seed, "n_estimators": trees, "max_depth": depth,
             "subsample": 0.8}  # subsampling makes each seed a fit of its own (fit_cache.seed_matters)
            for data in ("dtp/cartpole/medium-v0", "dtp/pendulum/medium-v0") for algorithm in ("rwdtp", "dtp-bc")
            for seed in range(seeds)]


def timed(grid, workers, folder):
    from distributed import Client

    from dtp_course.experiments import run_grid
    from dtp_course.experiments.distributed import local_cluster

    out = Path(folder) / f"grid-{workers}.csv"
    if workers == 0:
        start = time.perf_counter()
        run_grid(grid, out, progress=False)
        return time.perf_counter() - start
    with local_cluster(workers) as cluster, Client(cluster) as client:
        client.wait_for_workers(workers)
        start = time.perf_counter()
        run_grid(grid, out, progress=False, client=client)
        return time.perf_counter() - start


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=4)
    parser.add_argument("--trees", type=int, default=300)
    parser.add_argument("--depth", type=int, default=10)
    args = parser.parse_args()
    from dtp_course.store import load_dataset

    grid = cells(args.seeds, args.trees, args.depth)
    for dataset_id in {cell["dataset_id"] for cell in grid}:
        load_dataset(dataset_id, progress=False)
    print(f"{len(grid)} cells of K = {args.trees}, D = {args.depth}; load average {os.getloadavg()[0]:.2f}; {os.cpu_count()} cores")
    for workers in (0, 1, 2):
        with tempfile.TemporaryDirectory() as folder:
            os.environ["DTP_MODELS_DIR"] = str(Path(folder) / "models")  # every configuration fits afresh
            seconds = timed(grid, workers, folder)
        label = "in-process" if workers == 0 else f"{workers} worker{'s' * (workers > 1)}"
        print(f"{label:12s} {seconds:7.1f} s   {3600 * len(grid) / seconds:8.0f} cells/hour")
