"""Seconds to import dtp_course and its light entry points, against `import xgboost, gymnasium`, same run.

    python benchmarks/import_time.py [--repeats 5]

Each figure is the median of fresh interpreters (``python -c ...``), minus nothing: interpreter start-up is in
every number, the baseline's too. Bars: ``dtp-course --help`` and ``import dtp_course.returns`` under 1 s;
``import dtp_course`` at most 1.5x the baseline.
"""

import argparse
import os
import statistics
import subprocess
import sys
import time

CASES = {
    "baseline: import xgboost, gymnasium": [sys.executable, "-c", "import xgboost, gymnasium"],
    "python -c pass": [sys.executable, "-c", "pass"],
    "import dtp_course": [sys.executable, "-c", "import dtp_course"],
    "import dtp_course.returns": [sys.executable, "-c", "import dtp_course.returns"],
    "from dtp_course import RWDTP": [sys.executable, "-c", "from dtp_course import RWDTP"],
    "dtp-course --help": [sys.executable, "-m", "dtp_course.cli", "--help"],
}


def seconds(command, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run(command, check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}, median of {args.repeats} fresh interpreters")
    results = {name: seconds(command, args.repeats) for name, command in CASES.items()}
    baseline = results["baseline: import xgboost, gymnasium"]
    for name, value in results.items():
        print(f"{name:40s} {value:6.3f} s   {value / baseline:5.2f}x baseline")
