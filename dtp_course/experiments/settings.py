"""The settings every grid uses, one dataclass instance per domain.

Each value was chosen by an experiment recorded in the domain's data card
(``data/cards/*.md``, "How the settings were chosen"); the cards, not this
file, keep the measurements.
"""

from dataclasses import dataclass, field
from typing import Optional

from ..config import pick

# XGBoost's histogram with 64 bins instead of 256: the same scores, fits about 1.3x faster (benchmarks/fit_time.py).
FAST_XGB = {"max_bin": 64}


@dataclass(frozen=True)
class DomainSettings:
    """How one domain's grids fit and start their tree policies.

    Attributes
    ----------
    rwdtp : dict, RWDTP keyword arguments on top of :data:`TREE_DEFAULTS`
    rcdtp : dict, RCDTP keyword arguments on top of :data:`TREE_DEFAULTS`
    rwdtp_per_task : dict, task name -> RWDTP overrides for that task only
    rcdtp_target : str, RCDTP's start-target rule (:func:`dtp_course.experiments.grid.start_target`):
        ``"capped"`` (best episode return in the data, capped at the expert reference) or ``"best"``
    """

    rwdtp: dict = field(default_factory=dict)
    rcdtp: dict = field(default_factory=dict)
    rwdtp_per_task: dict = field(default_factory=dict)
    rcdtp_target: str = "best"

    def tree(self, algorithm, task=None):
        """Full keyword arguments of ``"rwdtp"``, ``"rcdtp"`` or ``"dtp-bc"`` (RWDTP with p = 0) on ``task``."""
        if algorithm == "rcdtp":
            return {**TREE_DEFAULTS["rcdtp"], **FAST_XGB, **self.rcdtp}
        settings = {**TREE_DEFAULTS["rwdtp"], **FAST_XGB, **self.rwdtp, **self.rwdtp_per_task.get(task, {})}
        if algorithm == "dtp-bc":
            settings["p"] = 0.0
        return settings


# The paper's K and D; gamma = 1, p = 4 for RWDTP (data/cards/locomotion.md).
TREE_DEFAULTS = {"rwdtp": dict(gamma=1.0, p=4.0, n_estimators=100, max_depth=11),
                 "rcdtp": dict(n_estimators=1000, max_depth=6)}

LOCOMOTION = DomainSettings(rcdtp_target="capped")
# Maze2d: p = 8 and a discount per maze, longer mazes a longer horizon (data/cards/maze2d.md).
MAZE2D = DomainSettings(rwdtp=dict(gamma=0.99, p=8.0),
                        rwdtp_per_task={"umaze": dict(gamma=0.99), "medium": dict(gamma=0.9975),
                                        "large": dict(gamma=0.9975)})
# Adroit: the paper's K = 50 for RWDTP, p = 0 except hammer's p = 4; RCDTP K = 300 for our 200k-step sets
# (data/cards/adroit.md).
ADROIT = DomainSettings(rwdtp=dict(p=0.0, n_estimators=50), rwdtp_per_task={"hammer": dict(p=4.0)},
                        rcdtp=dict(n_estimators=300), rcdtp_target="capped")
# Kitchen: p = 1, so the last task's steps keep weight (data/cards/kitchen.md).
KITCHEN = DomainSettings(rwdtp=dict(p=1.0))
# Racecar: 100 trees of depth 8 for RWDTP (gamma = 1), 300 of depth 6 for RCDTP; p and the start target are chosen
# on validation episodes of the training track (grids.racecar_validation_cells; data/cards/racecar.md).
RACECAR = DomainSettings(rwdtp=dict(gamma=1.0, n_estimators=100, max_depth=8),
                         rcdtp=dict(n_estimators=300, max_depth=6))


@dataclass(frozen=True)
class BaselineBudget:
    """A neural baseline's training budget: whichever of ``steps`` and ``seconds`` ends first.

    ``top`` is the share of episodes kept by return ("%BC"; 1.0 keeps all). With ``validate_every`` the run
    is scored every that many gradient steps on ``validate_episodes`` episodes of the validation block, stops
    after ``patience`` scores without a gain, and keeps its best validated parameters.
    """

    steps: int
    seconds: float
    top: float = 1.0
    validate_every: Optional[int] = None
    patience: Optional[int] = None
    validate_episodes: int = 10


# d3rlpy baselines in the maze2d grid: until the validation score stops improving (5 checks without a gain), at
# most 20 minutes of training on this 2-core machine.
NEURAL = {"bc": BaselineBudget(steps=1_000_000, seconds=1_200, validate_every=2_000, patience=5),
          "dt": BaselineBudget(steps=1_000_000, seconds=1_200, validate_every=250, patience=5, validate_episodes=5)}
QUICK_NEURAL = {"bc": BaselineBudget(steps=40, seconds=60, validate_every=20, patience=2, validate_episodes=1),
                "dt": BaselineBudget(steps=20, seconds=60, validate_every=10, patience=2, validate_episodes=1)}


def neural_budget(name):
    """The budget of baseline ``name`` ("bc" or "dt") in this mode."""
    return pick(NEURAL, QUICK_NEURAL)[name]
# The appendix's critic-guided trees: an IQL critic trained within this budget per dataset and seed picks the
# best of N actions sampled around the tree's action. The step cap binds (about 10 steps/s here).
IQL_BUDGET = BaselineBudget(steps=5_000, seconds=3_600)          # the v0 grid `iql` (a small critic)
QUICK_IQL_BUDGET = BaselineBudget(steps=200, seconds=60)
# The critic of `iql-test`: 50,000 gradient steps, about 21 minutes on one quiet core of this machine (40 steps/s:
# 47,976 and 48,212 steps in 20 minutes on hopper and halfcheetah medium). A step budget, so the same seed gives
# the same critic on a busy machine too: 20 minutes beside other jobs (load 3-5) gave 12,012 and 13,254 steps.
# The two hours only stop a starved run; the rows say which budget ended each critic.
IQL_TEST_BUDGET = BaselineBudget(steps=50_000, seconds=7_200)
GUIDED = dict(n_samples=10, std=0.2)


def iql_budget():
    return pick(IQL_BUDGET, QUICK_IQL_BUDGET)


def iql_test_budget():
    return pick(IQL_TEST_BUDGET, QUICK_IQL_BUDGET)


def evaluation_episodes():
    """Episodes per grid cell: 10, quick mode 2."""
    return pick(10, 2)
