"""Notebook 06's zero-shot table at full size: RCDTP (300 trees) and DT on every track, 10 episodes each.

    python benchmarks/racecar_zero_shot.py            # full mode; DT_SECONDS=600 by default

Measured on the shared 2-core AMD EPYC (load ~8), 2026-12-12, wall 25 min:
RCDTP fit 110 s; laps (std, crash rate) kidney 1.139 (0.009, 0.0), oval 1.129 (0.012, 0.0),
lshape 0.712 (0.235, 0.3), wavy 0.955 (0.019, 0.0). DT 24 steps in 616 s: kidney 1.562 (0.006, 0.0),
oval 1.496 (0.005, 0.0), lshape 0.275 (0.118, 1.0), wavy 0.255 (0.153, 1.0).
"""

import os
from functools import partial

import gymnasium as gym

from dtp_course import RCDTP, evaluate, load_dataset
from dtp_course.baselines import train_baseline
from dtp_course.envs import RACECAR_ID
from dtp_course.envs.tracks import TRACK_NAMES


def laps_per_track(label, policy, episodes=10, seed=100):
    for name in TRACK_NAMES:
        result = evaluate(policy, partial(gym.make, RACECAR_ID, track=name), episodes=episodes, seed=seed,
                          progress=False)
        crash_rate = (result.lengths < 500).mean()
        print(f"{label} {name}: laps {result.returns.mean():.3f} ± {result.returns.std():.3f}, "
              f"crash rate {crash_rate:.1f}", flush=True)


def main():
    data = load_dataset("dtp/racecar/train-track-v0")
    rcdtp = RCDTP(n_estimators=300, max_depth=6, seed=0, verbose=False).fit(data)
    print(f"RCDTP fit {rcdtp.fit_time_:.0f} s", flush=True)
    laps_per_track("RCDTP", rcdtp)
    dt = train_baseline("dt", data, steps=300, seconds=float(os.environ.get("DT_SECONDS", 600)), seed=0,
                        progress=False)
    print(dt, flush=True)
    laps_per_track("DT", dt)


if __name__ == "__main__":
    main()
