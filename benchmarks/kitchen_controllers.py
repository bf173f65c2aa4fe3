"""Success rates of the scripted Franka Kitchen controllers (data/cards/kitchen.md).

    python benchmarks/kitchen_controllers.py [--episodes 20] [--noise 0.0] -> results/kitchen_controllers.csv

Each subtask alone from the start pose, then the four-target chain, over seeded episodes of
dtp/FrankaKitchen-v0 (400 steps) with every subtask counted (tasks_to_complete = all).
"""

import argparse
import csv
import time

from dtp_course.config import REPO_ROOT
from dtp_course.demonstrators import kitchen

parser = argparse.ArgumentParser()
parser.add_argument("--episodes", type=int, default=20)
parser.add_argument("--noise", type=float, default=0.0)
args = parser.parse_args()
chains = [[task] for task in kitchen.ALL_TASKS] + [list(kitchen.TARGET_TASKS)]
rows = []
for tasks in chains:
    start = time.time()
    result = kitchen.measure_demonstrator(tasks, episodes=args.episodes, seed=0, action_noise=args.noise)
    row = {"tasks": " > ".join(tasks), "episodes": args.episodes, "action_noise": args.noise,
           "success_rate": result["success_rate"],
           "per_task": "; ".join(f"{k} {v:.2f}" for k, v in result["per_task"].items()),
           "mean_steps": round(result["mean_steps"], 1), "seconds": round(time.time() - start, 1)}
    print(row, flush=True)
    rows.append(row)
out = REPO_ROOT / "results" / f"kitchen_controllers_noise{args.noise:g}.csv"
with out.open("w", newline="") as handle:
    writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
print("wrote", out)
