import sys; from pathlib import Path; sys.path.insert(0, str(Path(__file__).resolve().parent))
from nbbuild import md, code, write

cells = [
md(r"""
# 09 · The return power $p$: from behaviour cloning to return-weighted trees

**You need:** [02 · MuJoCo locomotion](02_mujoco_locomotion.ipynb). **Run time:** about 2 minutes in full mode on
a 2-core CPU with the dataset on disk (three RWDTP fits on walker2d's medium-replay set with 10 live test episodes
each, and three more in Exercise 3; the sweeps of Sections 3 and 4 are read from `results/p_sweep_test.csv` and `results/trees_test.csv`);
quick mode about a minute. The last cell prints this run's. **Next:** [10 · Speed](10_speed.ipynb). Terms:
[glossary](glossary.md). Scores and their ±: [how to read our numbers](reading_our_numbers.md).

**What you will learn**
- why $p = 0$ in RWDTP's weight $w_n = \tilde R_n^{\,p}$ is exactly behaviour cloning, and what raising $p$ does
  to the fit: fewer samples really count (the *effective sample size*);
- how the test score moves with $p$ on the four walker2d sets, three fits per point;
- how the number of trees $K$ and their depth $D$ trade score against fit time.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
import time

from dtp_course.config import quick_mode

lesson_start = time.perf_counter()
print("mode:", "quick (DTP_QUICK=1: small datasets, 2 live episodes)" if quick_mode() else "full")
"""),
md(r"""
## Setup
"""),
code(r"""
import json

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from IPython.display import Markdown, display

from dtp_course import RWDTP, evaluate, load_dataset, plots
from dtp_course.config import REPO_ROOT, pick
from dtp_course.experiments import grids
from dtp_course.experiments.grid import BLOCKS
from dtp_course.experiments.paper import d4rl_score
from dtp_course.experiments.settings import LOCOMOTION
from dtp_course.experiments.tables import beyond_noise, summarize_fits
from dtp_course.returns import discounted_returns, return_weights

SETTINGS = {**LOCOMOTION.tree("rwdtp"), "gamma": 1.0}       # p varies below
print("RWDTP:", SETTINGS)
TEST_SEED = BLOCKS["test"][0]
LIVE_EPISODES = pick(10, 2)
replay = load_dataset("dtp/walker2d/medium-replay-v1")
replay
"""),
md(r"""
## 1 · Why $p = 0$ is behaviour cloning

RWDTP minimises a weighted squared error,

$$J(\pi) = \sum_n w_n \,\lVert a_n - \pi(s_n) \rVert^2, \qquad w_n = \tilde R_n^{\,p}, \qquad
\tilde R_n = \frac{R_n - \min R}{\max R - \min R} \in [0, 1],$$

where $R_n = \sum_{k \ge t_n} \gamma^{k - t_n} r_k$ is the (discounted) reward still ahead of sample $n$ in its
episode; with $\gamma = 1$ it is the return-to-go. With $p = 0$ every weight is $\tilde R^0 = 1$ and $J$ is the
plain squared error of behaviour cloning. As $p$ grows, $\tilde R^p$ shrinks for every sample below the best,
fastest for the worst: the fit listens more and more to the samples with the most reward ahead (early steps of
good episodes; late steps of every episode have little ahead and lose weight too) and has fewer samples to
learn from. The effective sample size

$$n_\text{eff} = \frac{\left(\sum_n w_n\right)^2}{\sum_n w_n^2}$$

counts them: $n$ when all weights are equal, 1 when one sample carries all the weight.

**Think first:** at $p = 4$, what fraction of walker2d medium-replay's samples do you expect to really count?
"""),
code(r"""
# The key step in plain numpy: the return still ahead of every sample, scaled to [0, 1], to the power p
R = discounted_returns(replay.rewards, replay.episode_starts, gamma=SETTINGS["gamma"])
R_tilde = (R - R.min()) / (R.max() - R.min())
w_plain = R_tilde ** 4.0
assert np.allclose(w_plain, return_weights(R, 4.0)), "the library's weights are exactly these"
print(f"{len(R):,} samples; weights at p = 4 from {w_plain.min():.3g} to {w_plain.max():.3g}, "
      f"mean {w_plain.mean():.3f}")
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
powers = [0, 0.5, 1, 2, 3, 4, 5, 8]
ess = [(w.sum() ** 2 / (w ** 2).sum()) / len(w) for w in (return_weights(R, p) for p in powers)]
fig, ax = plt.subplots(figsize=(5, 3))
ax.plot(powers, ess, "o-")
ax.set(xlabel="p", ylabel="effective sample size / n", title="Higher p: fewer samples really count")
fig.tight_layout()
display(Markdown(f"At $p = 4$ the effective sample size is **{ess[powers.index(4)]:.1%}** of the "
                 f"{len(R):,} steps; at $p = 1$, {ess[powers.index(1)]:.1%}."))
"""),
code(r"""
# NBVAL_CHECK_OUTPUT
print("p = 0 gives weight 1 to every sample:", bool(np.all(return_weights(R, 0.0) == 1.0)))
"""),
md(r"""
## 2 · Live: three values of $p$ on walker2d medium-replay

One fit per $p$, on the data as stored, scored on the first episodes of the test block:
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
live = []
for p in (0.0, 1.0, 4.0):
    policy = RWDTP(**{**SETTINGS, "p": p}, seed=0, verbose=False).fit(replay)
    result = evaluate(policy, replay, episodes=LIVE_EPISODES, seed=TEST_SEED, progress=False)
    live.append({"p": p, "score": result.mean_score, "score_sem": result.score_sem,
                 "score (D4RL's)": float(d4rl_score(replay.dataset_id, [result.mean_return])[0]),
                 "fit seconds": policy.fit_time_})
live = pd.DataFrame(live)
print(f"one fit per p; score: our scale, score_sem: its standard error over the {LIVE_EPISODES} test episodes "
      "(not over fits); score (D4RL's): the same episodes on D4RL's scale")
live.round(2)
"""),
md(r"""
## 3 · The sweep over $p$ on all four walker2d sets

`dtp-course reproduce p-sweep-test --seeds 0 1 2`: RWDTP ($\gamma = 1$) at $p \in \{0, 1, 2, 4, 5\}$ on each
walker2d set, three datasets per point (fit 0: the data as stored; fits 1-2: bootstrap resamples of its episodes),
each played on the 50 episodes of the test block (the cell prints the counts). This sweep chooses nothing: it shows the trend. The band is the
standard deviation over the three fits. The $p = 0$ points are [lesson 02](02_mujoco_locomotion.ipynb)'s DTP-BC
cells of Table 1 wherever validation kept the paper's trees' size (the same settings, data draws and test
episodes, so the same fits), and so are its RWDTP cells wherever validation chose $p = 4$ and that size.
"""),
code(r"""
sweep = pd.read_csv(REPO_ROOT / "results" / "p_sweep_test.csv")
sweep["p"] = sweep["settings"].map(lambda s: json.loads(s)["p"])
sweep["dataset"] = sweep["dataset_id"].str.extract(r"walker2d/([a-z-]+)-v1")[0]
fixed = {k: v for k, v in json.loads(sweep["settings"].iloc[0]).items() if k not in ("p", "seed")}
print("fixed settings of every point:", fixed)
points = summarize_fits(sweep, by=("dataset", "p"))
print(f"test episodes per fit: {', '.join(map(str, sweep['episodes'].unique()))}; fits per point: "
      f"{', '.join(map(str, sorted(points['fits'].unique())))}")
assert len(points) == 4 * 5 and (points["fits"] == 3).all(), "run `dtp-course reproduce p-sweep-test` to the end first"
pivot = points.pivot(index="p", columns="dataset", values="score")[[k for k in grids.KINDS if k in set(points["dataset"])]]
pivot_d4rl = points.pivot(index="p", columns="dataset", values="score_d4rl")[list(pivot.columns)]
print("mean over 3 fits, our scale:")
display(pivot.round(1))
print("the same cells on D4RL's scale:")
pivot_d4rl.round(1)
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
fig, ax = plt.subplots(figsize=(7, 3.8))
for dataset, part in points.groupby("dataset"):
    part = part.sort_values("p")
    ax.plot(part["p"], part["score"], "o-", label=dataset)
    ax.fill_between(part["p"], part["score"] - part["score_std_over_fits"], part["score"] + part["score_std_over_fits"],
                    alpha=0.2)
ax.set(xlabel="return power p (0 = behaviour cloning)", ylabel="normalized score, our scale",
       title="walker2d, test block: mean over 3 fits; band: sd over fits")
plots.second_scale(ax, replay.dataset_id, replay.ref_min_score, replay.ref_max_score)   # every line is walker2d
ax.legend()
fig.tight_layout()
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
cell = points.set_index(["dataset", "p"])

def gain(dataset):
    column = pivot[dataset].round(1)          # the numbers of the printed table
    d4rl = pivot_d4rl[dataset].round(1)
    best = column.idxmax()
    if best == 0.0:
        return (f"- **{dataset}**: $p = 0$ scores highest ({column.loc[0.0]:.1f}, {d4rl.loc[0.0]:.1f}); no $p > 0$ "
                "beats behaviour cloning")
    verdict = ("beyond the noise" if beyond_noise(cell.loc[(dataset, best)], cell.loc[(dataset, 0.0)])
               else "within the noise: two standard errors of the difference cover it")
    fixed = ("beyond the noise" if beyond_noise(cell.loc[(dataset, 4.0)], cell.loc[(dataset, 0.0)])
             else "within the noise")
    return (f"- **{dataset}**: {column.loc[0.0]:.1f} ({d4rl.loc[0.0]:.1f}) at $p = 0$, {column.max():.1f} "
            f"({d4rl.loc[best]:.1f}) at the best $p = {best:g}$, {verdict}; at the sweep's fixed $p = 4$ "
            f"({column.loc[4.0]:.1f}, {d4rl.loc[4.0]:.1f}): {fixed}")

display(Markdown("Our scale, D4RL's in brackets. From behaviour cloning to the best $p$ (the best of five means on these same episodes, so read "
                 "it as an upper estimate), and to the $p = 4$ fixed before this sweep (no choice made here):\n"
                 + "\n".join(gain(d) for d in pivot.columns)))
helps_at_4 = [d for d in pivot.columns if beyond_noise(cell.loc[(d, 4.0)], cell.loc[(d, 0.0)])]
"""),
md(r"""
## 4 · Trees: how many, how deep?

`dtp-course reproduce trees-test --seeds 0 1 2`: on walker2d medium-replay, RWDTP ($\gamma = 1$, $p = 4$) with
$K$ trees of depth $D$, three fits per cell on the test block. Deeper trees cut the data finer; more trees refine
the sum. The cell $K = 100$, $D = 11$ is Section 3's $p = 4$ point on medium-replay again (the same fits).
**Think first:** how should fit time grow with $K$, and with $D$?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
trees = pd.read_csv(REPO_ROOT / "results" / "trees_test.csv")
settings = trees["settings"].map(json.loads)
trees["K"], trees["D"] = settings.map(lambda s: s["n_estimators"]), settings.map(lambda s: s["max_depth"])
print("fixed settings of every cell:", {k: v for k, v in settings.iloc[0].items()
                                        if k not in ("n_estimators", "max_depth", "seed")})
machines = trees["machine"].astype(str).str.split(", load").str[0].unique()
loads = trees["machine"].astype(str).str.extract(r"load ([0-9.]+)")[0].astype(float)
print(f"fit seconds are wall-clock on {', '.join(machines)} beside other jobs (load {loads.min():.1f}-{loads.max():.1f}):",
      "read them as rough (they need not grow smoothly with K and D)")
cells = summarize_fits(trees, by=("K", "D"))
assert len(cells) == 16 and (cells["fits"] == 3).all(), "run `dtp-course reproduce trees-test` to the end first"
fig, axes = plt.subplots(1, 2, figsize=(12, 3.5))
for ax, value, label in ((axes[0], "score", "test score (our scale),\nmean of 3 fits"),
                         (axes[1], "fit_seconds", "fit time (s)")):
    grid = cells.pivot(index="D", columns="K", values=value)
    im = ax.imshow(grid.values, cmap="viridis", aspect="auto", origin="lower")
    ax.set_xticks(range(len(grid.columns)), grid.columns)
    ax.set_yticks(range(len(grid.index)), grid.index)
    for (i, j), v in np.ndenumerate(grid.values):
        ax.text(j, i, f"{v:.0f}", ha="center", va="center", color="white")
    ax.set(xlabel="trees K", ylabel="max depth D", title=f"walker2d medium-replay: {label}")
    fig.colorbar(im, ax=ax)
fig.tight_layout()
plt.show()
print("the same scores on D4RL's scale (rows: depth D, columns: trees K):")
display(cells.pivot(index="D", columns="K", values="score_d4rl").round(1))
best = cells.loc[cells["score"].idxmax()]
default = cells.set_index(["K", "D"]).loc[(SETTINGS["n_estimators"], SETTINGS["max_depth"])]
display(Markdown(f"Best cell: K = {best['K']:.0f}, D = {best['D']:.0f}, **{best['score']:.1f}** ± "
                 f"{best['score_std_over_fits']:.1f} (sd over fits; our scale, {best['score_d4rl']:.1f} on "
                 f"D4RL's), fitted in {best['fit_seconds']:.0f} s; "
                 f"the course's default K = {SETTINGS['n_estimators']}, D = {SETTINGS['max_depth']} scores "
                 f"{default['score']:.1f} ± {default['score_std_over_fits']:.1f} in {default['fit_seconds']:.0f} s: "
                 + ("the same cell." if (best["K"], best["D"]) == (SETTINGS["n_estimators"], SETTINGS["max_depth"])
                    else "the best is ahead beyond the noise." if beyond_noise(best, default)
                    else "the difference is within the noise (two standard errors of it), and the best of 16 "
                         "noisy means flatters itself.")))
"""),
md(r"""
## Takeaways
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
display(Markdown(
    "- $p = 0$ is behaviour cloning with trees; $p > 0$ moves the fit towards the best returns at the cost of "
    "effective sample size (Section 1).\n"
    f"- At the sweep's fixed $p = 4$ (Table 1 plays what validation chose per set, lesson 02), return weighting "
    f"beat behaviour cloning beyond the noise on **{len(helps_at_4)} of "
    f"{len(pivot.columns)}** walker2d sets" + (f" ({', '.join(helps_at_4)})" if helps_at_4 else "")
    + " (Section 3). Compare that with what you expected: one might think the trade pays most where the data mix "
    "qualities (medium-replay, medium-expert) and least on data from one policy.\n"
    "- More and deeper trees are not free: Section 4 shows what they cost in fit time and whether they bought any "
    "score on this set. Choose $K$, $D$ and $p$ on validation episodes, not on the test block; these sweeps show "
    "the landscape, they do not choose."))
"""),
md(r"""

## Exercises

### Exercise 1 · The effective sample size by hand

Write `effective_sample_size(w)` $= (\sum w)^2 / \sum w^2$ and check it on RWDTP's weights at $p = 2$.
"""),
code(r"""
def check_ess(function):
    assert function is not None, "define effective_sample_size first"
    assert np.isclose(function(np.ones(10)), 10), "equal weights: n"
    assert np.isclose(function(np.r_[1.0, np.zeros(9)]), 1), "one sample with all the weight: 1"
    w = return_weights(R, 2.0)
    assert np.isclose(function(w), w.sum() ** 2 / (w ** 2).sum())
    print(f"correct: n_eff at p = 2 is {function(w):,.0f} of {len(w):,}")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
effective_sample_size = None  # your code: def effective_sample_size(w): ...
check_ess(effective_sample_size)
"""),
code(r"""
# Worked solution
def effective_sample_size(w):
    w = np.asarray(w, dtype=float)
    return w.sum() ** 2 / (w ** 2).sum()

check_ess(effective_sample_size)
""", hidden=True),
md(r"""
### Exercise 2 · Which set gains most from weighting?

From Section 3's `pivot`, find the walker2d set with the largest gain from $p = 0$ to its best $p$. Return its
name. **Think first:** which kind of data has the most to gain?
"""),
code(r"""
def check_gain(name):
    assert name is not None, "set your_set first"
    expected = (pivot.max() - pivot.loc[0.0]).idxmax()
    assert name == expected, "largest of (best score over p) - (score at p = 0)"
    print(f"correct: {name} gains {(pivot.max() - pivot.loc[0.0]).max():.1f} points")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
your_set = None  # your code
check_gain(your_set)
"""),
code(r"""
# Worked solution
check_gain((pivot.max() - pivot.loc[0.0]).idxmax())
""", hidden=True),
md(r"""
### Exercise 3 · Depth, live

Fit RWDTP with $p = 4$ at depths 3, 6 and 11 on `replay` and score each on `LIVE_EPISODES` test episodes.
Return a DataFrame with columns `depth`, `score` (our scale), `score (D4RL's)` and `fit seconds`.
"""),
code(r"""
def check_depths(table):
    assert table is not None, "return the DataFrame"
    assert list(table["depth"]) == [3, 6, 11], "one row per depth, in order"
    assert {"score", "score (D4RL's)", "fit seconds"} <= set(table.columns), \
        "columns depth, score, score (D4RL's) and fit seconds"
    assert np.isclose(table.set_index("depth").loc[11, "score"], live.set_index("p").loc[4.0, "score"]), \
        "depth 11 with p = 4 is Section 2's p = 4 fit: the same settings, seed and episodes"
    assert np.isclose(table.set_index("depth").loc[11, "score (D4RL's)"],
                      live.set_index("p").loc[4.0, "score (D4RL's)"]), "d4rl_score of the episodes' returns, averaged"
    assert (table["fit seconds"] > 0).all(), "fit seconds: policy.fit_time_"
    print("correct:")
    display(table.round(2))
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
your_table = None  # your code
check_depths(your_table)
"""),
code(r"""
# Worked solution
def depth_table(dataset, depths):
    rows = []
    for depth in depths:
        policy = RWDTP(**{**SETTINGS, "p": 4.0, "max_depth": depth}, seed=0, verbose=False).fit(dataset)
        result = evaluate(policy, dataset, episodes=LIVE_EPISODES, seed=TEST_SEED, progress=False)
        rows.append({"depth": depth, "score": result.mean_score,
                     "score (D4RL's)": float(d4rl_score(dataset.dataset_id, [result.mean_return])[0]),
                     "fit seconds": policy.fit_time_})
    return pd.DataFrame(rows)

check_depths(depth_table(replay, [3, 6, 11]))
""", hidden=True),
md(r"""
## Questions
1. What is the effective sample size of RWDTP's weights at $p = 0$, and how does it change as $p$ grows?
2. On which kind of data should a large $p$ help, and on which should it not matter?
3. Why can too large a $p$ hurt?
4. The sweeps here are on the test block. Why would choosing $p$ from them be wrong?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
print(f"this run: {(time.perf_counter() - lesson_start) / 60:.1f} minutes")
"""),
md(r"""
**Next:** [10 · Speed](10_speed.ipynb).
"""),
]
write(sys.argv[1] if len(sys.argv) > 1 else str(Path(__file__).resolve().parents[2] / "notebooks") + "/" + "09_return_power_p.ipynb", cells)
