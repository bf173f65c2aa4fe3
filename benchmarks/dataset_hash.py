"""Seconds to verify a dataset's content hash (done on every load), against reading it from disk, same run.

    python benchmarks/dataset_hash.py [--dataset dtp/hopper/expert-v0]
    python benchmarks/dataset_hash.py --synthetic 1000000      # random arrays of hopper's shapes, no dataset needed

The bar: a 1M-step locomotion set verifies in well under a second.
"""

import argparse
import os
import time

from dtp_course.dataset import content_hash
from dtp_course.store import load_dataset

if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", default="dtp/hopper/expert-v0")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--synthetic", type=int, help="steps of a random dataset with hopper's shapes instead")
    args = parser.parse_args()
    if args.synthetic:
        import numpy as np
        from gymnasium import spaces

        from dtp_course.dataset import OfflineDataset

        rng = np.random.default_rng(0)
        n = args.synthetic
        start = time.perf_counter()
        data = OfflineDataset.from_arrays(rng.normal(size=(n, 11)).astype(np.float32),
                                          rng.uniform(-1, 1, (n, 3)).astype(np.float32), rng.normal(size=n),
                                          np.arange(n) % 1000 == 0, spaces.Box(-1, 1, (3,), np.float32))
        read = time.perf_counter() - start
        what = "built in memory (with its checks)"
    else:
        load_dataset(args.dataset)  # made first if missing
        start = time.perf_counter()
        data = load_dataset(args.dataset, verify=False, progress=False)
        read = time.perf_counter() - start
        what = "read from disk (no check)"
    hashes = []
    for _ in range(args.repeats):
        start = time.perf_counter()
        content_hash(data)
        hashes.append(time.perf_counter() - start)
    mb = sum(getattr(data, name).nbytes for name in ("observations", "actions", "rewards", "next_observations",
                                                     "terminations", "truncations", "episode_starts", "timesteps"))
    print(f"{data!r}; {mb / 1e6:.0f} MB of arrays; load average {os.getloadavg()[0]:.2f}")
    print(f"{what:34s} {read:6.2f} s")
    print(f"{'content hash (SHA-256)':34s} {min(hashes):6.3f} s  (best of {args.repeats}; {mb / 1e6 / min(hashes):.0f} MB/s)")
