"""Seconds to verify a dataset's content hash (done on every load), against reading it from disk, same run.

    python benchmarks/dataset_hash.py [--dataset dtp/hopper/expert-v0]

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
    args = parser.parse_args()
    load_dataset(args.dataset)  # made first if missing
    start = time.perf_counter()
    data = load_dataset(args.dataset, verify=False, progress=False)
    read = time.perf_counter() - start
    hashes = []
    for _ in range(args.repeats):
        start = time.perf_counter()
        content_hash(data)
        hashes.append(time.perf_counter() - start)
    mb = sum(getattr(data, name).nbytes for name in ("observations", "actions", "rewards", "next_observations",
                                                     "terminations", "truncations", "episode_starts", "timesteps"))
    print(f"{data!r}; {mb / 1e6:.0f} MB of arrays; load average {os.getloadavg()[0]:.2f}")
    print(f"read from disk (no check)  {read:6.2f} s")
    print(f"content hash (SHA-256)     {min(hashes):6.3f} s  (best of {args.repeats}; {mb / 1e6 / min(hashes):.0f} MB/s)")
