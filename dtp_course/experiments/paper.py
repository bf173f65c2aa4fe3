"""The paper's published numbers (Koirala & Fleming, CoRL 2024), on D4RL's data, for comparison only.

Normalized scores on D4RL's scale; pairs are (RWDTP, RCDTP). Nothing here is
used to compute any of our results.
"""

# Table 1, Gym-MuJoCo (D4RL v2).
TABLE1 = {
    ("halfcheetah", "medium"): (42.11, 41.44), ("halfcheetah", "medium-replay"): (40.03, 40.08),
    ("halfcheetah", "medium-expert"): (85.40, 86.22), ("halfcheetah", "expert"): (90.70, 91.24),
    ("hopper", "medium"): (55.01, 61.52), ("hopper", "medium-replay"): (84.10, 83.88),
    ("hopper", "medium-expert"): (111.24, 111.13), ("hopper", "expert"): (111.39, 110.92),
    ("walker2d", "medium"): (79.48, 79.62), ("walker2d", "medium-replay"): (60.96, 75.02),
    ("walker2d", "medium-expert"): (109.16, 85.99), ("walker2d", "expert"): (108.60, 108.15),
}
# Delayed rewards on hopper: all reward at the episode's last step.
DELAYED = {"medium": (53.96, 49.78), "medium-replay": (78.89, 52.91),
           "medium-expert": (110.37, 46.65), "expert": (110.67, 111.92)}
# Maze2d (sparse reward): umaze, medium, large.
MAZE2D = {
    "rwdtp": (64.74, 56.51, 76.96), "rcdtp": (101.61, 63.37, 73.66), "dtp-bc": (9.38, 11.61, 3.85),
    "bc-100": (0.36, 0.79, 2.26), "bc-10": (12.18, 14.25, 11.32), "dt": (18.08, 31.71, 35.66),
}
# Adroit (expert data).
ADROIT = {"pen": (120.65, 112.21), "door": (105.00, 106.42), "hammer": (126.00, 125.23),
          "relocate": (110.62, 109.72)}
# Franka Kitchen (D4RL's human data).
KITCHEN = {"complete": (50.0, 60.0), "partial": (45.0, 40.0), "mixed": (50.0, 45.0)}
# Averages over the six non-expert locomotion datasets with an IQL critic choosing among N sampled actions.
IQL_AVERAGES = {"rwdtp": 60.28, "rcdtp": 63.59, "rwdtp+iql": 72.99, "rcdtp+iql": 73.37, "iql": 67.47}
# The gradient steps IQL's authors train for on Gym-MuJoCo (Kostrikov et al. 2022; their code's max_steps = 1e6).
IQL_GRADIENT_STEPS = 1_000_000
# The gradient steps of the Decision Transformer on Gym-MuJoCo (Chen et al. 2021; their gym experiment's
# max_iters = 10 of num_steps_per_iter = 10,000).
DT_GRADIENT_STEPS = 100_000
# D4RL's reference returns (random, expert), to put our scores on D4RL's scale.
D4RL_REFERENCES = {  # as the method sheet gives them (D4RL's infos, rounded)
    "hopper": (-20.27, 3234.3), "halfcheetah": (-280.18, 12135.0), "walker2d": (1.63, 4592.3),
    "pen": (96.26, 3076.83), "door": (-56.51, 2880.57), "hammer": (-274.86, 12794.13), "relocate": (-6.43, 4233.88),
    "kitchen": (0.0, 4.0), "maze2d-umaze": (23.85, 161.86), "maze2d-medium": (13.13, 277.39),
    "maze2d-large": (6.7, 273.99),
}


def tree_score(pair, algorithm):
    """The RWDTP or RCDTP entry of a (RWDTP, RCDTP) pair; NaN for anything else or no pair."""
    import math

    column = {"rwdtp": 0, "rcdtp": 1}
    return pair[column[algorithm]] if pair is not None and algorithm in column else math.nan


def d4rl_references(dataset_id):
    """D4RL's (random, expert) returns for one of our dataset ids (``dtp/hopper/medium-v0`` -> hopper's), or None."""
    parts = dataset_id.split("/")
    if len(parts) < 3 or parts[0] != "dtp":
        return None
    domain, name = parts[1], parts[2].rsplit("-v", 1)[0]
    key = f"maze2d-{name}" if domain == "maze2d" else domain
    return D4RL_REFERENCES.get(key)


def d4rl_points_per_point(dataset_id, ref_min_score, ref_max_score):
    """How many points of D4RL's scale one point of ours is worth on this dataset's task.

    Both scales are affine in the episode return, so a score *difference* converts by this one factor:
    (our expert - our random) / (D4RL's expert - D4RL's random). ``ref_min_score``, ``ref_max_score``: our
    references (the dataset's). NaN where D4RL has no such task.
    """
    references = d4rl_references(dataset_id)
    if references is None:
        return float("nan")
    low, high = references
    return (ref_max_score - ref_min_score) / (high - low)


def d4rl_score(dataset_id, returns):
    """``returns`` on D4RL's normalized scale for this dataset's task (NaN where D4RL has no such task)."""
    import numpy as np

    references = d4rl_references(dataset_id)
    returns = np.asarray(returns, dtype=np.float64)
    if references is None:
        return np.full_like(returns, np.nan)
    low, high = references
    return 100.0 * (returns - low) / (high - low)
