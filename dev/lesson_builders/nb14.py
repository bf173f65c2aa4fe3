import sys; from pathlib import Path; sys.path.insert(0, str(Path(__file__).resolve().parent))
from nbbuild import md, code, write

cells = [
md(r"""
# 14 · When trees work, and when they fail

**You need:** the lessons before this one, at least [01](01_cartpole_pendulum.ipynb),
[02](02_mujoco_locomotion.ipynb) and [05](05_maze2d.ipynb). **Run time:** under a minute (full and quick mode):
it reads the committed grids in `results/`, it fits nothing. **Next:** the open questions at the end.
Terms: [glossary](glossary.md). Scores and their ±: [how to read our numbers](reading_our_numbers.md).

**What you will learn**
- to read the course's evidence as a whole: where the two tree policies beat cloning the data, where they only
  match it, and where they fail;
- which property of the *data* decides each case, more than any setting of the trees;
- what is still open.

Every number below is computed in this notebook from the committed grid CSVs (`dtp-course reproduce GRID`
writes them), so the sentences stay true when a grid is run again. The ± are standard deviations over the rows
of a cell (its seeds or fits); each grid's own lesson says what those rows are.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
import json
import time

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from IPython.display import Markdown, display

from dtp_course.config import REPO_ROOT
from dtp_course.experiments import grids as experiment_grids, paper

lesson_start = time.perf_counter()
RESULTS = REPO_ROOT / "results"


def grid(name):
    # one committed grid, with the cell's settings parsed and a short dataset name
    frame = pd.read_csv(RESULTS / f"{name}.csv")
    frame["settings"] = frame["settings"].map(json.loads)
    frame["dataset"] = frame["dataset_id"].str.split("/").str[1:].str.join(" ").str.replace(r"-v\d$", "", regex=True)
    return frame


def mean_sd(frame, by):
    return frame.groupby(by, sort=False)["score"].agg(["mean", "std", "size"]).round(1)


grids = {name: grid(name) for name in ("table1", "maze2d", "adroit", "kitchen_test", "kitchen_mixed",
                                       "delayed_rewards", "p_sweep")}
print({name: len(frame) for name, frame in grids.items()}, "rows")
"""),
md(r"""
## Section 1 · Where the data already hold the answer

On **expert** data a policy only has to copy. Plain behaviour cloning with trees (DTP-BC, $p = 0$) is then as
good as return weighting, and both sit near 100 on our scale. The $p$ sweep of
[lesson 09](09_return_power_p.ipynb) measured it on walker2d:

**Think first:** on which of the four walker2d datasets should $p$ matter most?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
sweep = grids["p_sweep"].assign(p=lambda f: f["settings"].map(lambda s: s["p"]))
by_p = sweep.pivot_table(index="dataset", columns="p", values="score", aggfunc="mean").round(1)
by_p
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
gain = (by_p.max(axis=1) - by_p[0.0]).sort_values()
display(Markdown(
    f"Return weighting adds **{gain.iloc[0]:.1f}** points over DTP-BC on *{gain.index[0]}* and "
    f"**{gain.iloc[-1]:.1f}** on *{gain.index[-1]}* (the best $p$ against $p = 0$, table above). Where the data "
    "are one behaviour, there is nothing to choose between; where they mix good and bad episodes, choosing is "
    "the method."))
"""),
md(r"""
## Section 2 · Where weighting earns its keep: sparse rewards on goal-agnostic data

In the mazes of [lesson 05](05_maze2d.ipynb) the planner wanders between random cells; the reward pays only
for being at one fixed goal. Cloning copies the wandering. Return weighting keeps the samples that lead to the goal.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
maze = grids["maze2d"].copy()
maze["method"] = np.where(maze["algorithm"] == "bc",
                          "bc-" + maze["settings"].map(lambda s: f"{100 * s.get('top', 1.0):.0f}%"), maze["algorithm"])
maze_table = maze.pivot_table(index="dataset", columns="method", values="score", aggfunc="mean").round(1)
paper_maze = pd.DataFrame(paper.MAZE2D, index=["maze2d umaze", "maze2d medium", "maze2d large"]).round(1)
maze_table.join(paper_maze.add_prefix("paper "))
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
baselines = [c for c in maze_table.columns if c not in ("rwdtp", "rcdtp")]
margin = (maze_table["rwdtp"] - maze_table[baselines].max(axis=1))
rcdtp_margin = maze_table["rcdtp"] - maze_table[baselines].max(axis=1)
display(Markdown(
    (f"RWDTP beats the best cloning baseline in every maze, by **{margin.min():.1f}** to **{margin.max():.1f}** points. "
     if margin.min() > 0 else f"RWDTP beats the best cloning baseline in {int((margin > 0).sum())} of 3 mazes. ")
    + f"RCDTP beats it in {int((rcdtp_margin > 0).sum())} of 3; in the large maze it scores "
    f"{maze_table.loc['maze2d large', 'rcdtp']:.1f}, where the paper has {paper.MAZE2D['rcdtp'][2]:.1f}. "
    "Its start target can ask for no more than the best segment of the data earned, and in our data no segment "
    "stays at the goal (lesson 05, Section 4)."))
"""),
md(r"""
## Section 3 · Where trees fail

Three failures recur across the course, each a property of the data:

1. **The data never show the behaviour.** Our Adroit pen demonstrator only holds the pen, so the trees only hold
   it too ([lesson 03](03_adroit.ipynb)); no weighting can find a skill that is not in the data.
2. **The state does not say what comes next.** When kitchen *mixed* demonstrations do their subtasks in a random
   order, the same state leads to different parts in the data, and the observation does not tell which one is
   due. Done in a fixed order, the same kind of data chain ([lesson 04](04_franka_kitchen.ipynb), Section 6;
   the sentence under the table below).
3. **Asking for more than the data delivered.** RCDTP follows its target until the target leaves what the
   data did, then fails ([lesson 01](01_cartpole_pendulum.ipynb) on Pendulum,
   [lesson 12](12_return_conditioning.ipynb) on locomotion).
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
course_sets = grids["kitchen_test"][grids["kitchen_test"]["dataset_id"].isin(experiment_grids.KITCHEN_COURSE_IDS.values())]
kitchen = mean_sd(course_sets, ["dataset_id", "algorithm"]).reset_index()   # 3 fits x 50 test episodes
kind = {dataset_id: kind for kind, dataset_id in experiment_grids.KITCHEN_COURSE_IDS.items()}
kitchen["dataset"] = kitchen.pop("dataset_id").str.split("/").str[1:].str.join(" ")
kitchen["paper"] = [paper.tree_score(paper.KITCHEN.get(kind["dtp/" + d.replace(" ", "/")]), a)
                    for d, a in zip(kitchen["dataset"], kitchen["algorithm"])]
adroit = mean_sd(grids["adroit"], ["dataset", "algorithm"]).reset_index()
adroit["paper"] = [paper.tree_score(paper.ADROIT.get(d.split()[0]), a) for d, a in zip(adroit["dataset"], adroit["algorithm"])]
pd.concat([kitchen, adroit]).rename(columns={"mean": "score", "std": "sd", "size": "rows"})
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
order = grids["kitchen_mixed"]
order = order[order["episode_steps"].isna()] if "episode_steps" in order else order
order = order.groupby(["dataset_id", "algorithm"])["score"].mean()
shuffled, fixed = "dtp/kitchen/mixed-shuffled-v1", "dtp/kitchen/mixed-v1"
display(Markdown(
    "Kitchen *mixed* on validation episodes (one fit each), RWDTP / RCDTP: random order "
    f"**{order[(shuffled, 'rwdtp')]:.1f} / {order[(shuffled, 'rcdtp')]:.1f}**, "
    f"fixed order **{order[(fixed, 'rwdtp')]:.1f} / {order[(fixed, 'rcdtp')]:.1f}**, "
    "the same targets and the same kind of draw."))
size = grids["kitchen_test"].groupby(["dataset_id", "algorithm"])["score"].mean()
display(Markdown(
    "On the test block (3 fits each), four times the demonstrations moved *mixed* from RWDTP / RCDTP "
    f"**{size[('dtp/kitchen/mixed-v1', 'rwdtp')]:.1f} / {size[('dtp/kitchen/mixed-v1', 'rcdtp')]:.1f}** (100 episodes) to "
    f"**{size[('dtp/kitchen/mixed-400-v1', 'rwdtp')]:.1f} / {size[('dtp/kitchen/mixed-400-v1', 'rcdtp')]:.1f}** "
    f"(400, about D4RL's size; the paper: {paper.KITCHEN['mixed'][0]:.0f} / {paper.KITCHEN['mixed'][1]:.0f}). "
    "Lesson 04, Section 5, gives the spread over fits."))
"""),
md(r"""
## Section 4 · The paper's main table, on our data

Table 1 of the paper on our locomotion sets ([lesson 02](02_mujoco_locomotion.ipynb)), with the paper's numbers
on D4RL's data beside them. Ours are on our scale (100 = our demonstrator): compare them with the paper's only
where our demonstrator is as strong as D4RL's (lesson 02 gives both scales).
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
table1 = mean_sd(grids["table1"], ["dataset", "algorithm"])["mean"].unstack()
table1["paper rwdtp"] = [paper.tree_score(paper.TABLE1.get(tuple(d.split())), "rwdtp") for d in table1.index]
table1["paper rcdtp"] = [paper.tree_score(paper.TABLE1.get(tuple(d.split())), "rcdtp") for d in table1.index]
ax = table1[["rwdtp", "rcdtp"]].plot.barh(figsize=(7, 6), color=["tab:blue", "tab:orange"])
ax.scatter(table1["paper rwdtp"], np.arange(len(table1)) - 0.12, marker="D", color="navy", label="paper RWDTP (D4RL data)", zorder=3)
ax.scatter(table1["paper rcdtp"], np.arange(len(table1)) + 0.12, marker="D", color="darkred", label="paper RCDTP (D4RL data)", zorder=3)
ax.set(xlabel="normalized score (bars: ours, our scale; diamonds: the paper, D4RL's scale)", ylabel="",
       title="Table 1: mean over the grid's rows")
ax.legend(fontsize=8, loc="lower right");
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
replay = table1.loc[[i for i in table1.index if i.endswith("medium-replay")]]
display(Markdown(
    "On **medium-replay**, the data a replay buffer holds, the paper reports its strongest gains over the data "
    f"(hopper {paper.tree_score(paper.TABLE1.get(('hopper', 'medium-replay')), 'rwdtp'):.1f}); ours read "
    + ", ".join(f"{i.split()[0]} {row.rwdtp:.1f}" for i, row in replay.iterrows())
    + " for RWDTP. Whether trees can *stitch* good pieces of bad episodes is the question lesson 02 tests on "
    "data from a real replay buffer."))
"""),
md(r"""
## Exercises

### Exercise 1 · Is the gain larger than the noise?

A difference between two cells means something only when it is larger than their spread over fits. For each
kitchen set of the course, compute RWDTP's mean minus DTP-BC's mean over the fits of `course_sets`
(Section 3), and the standard error of that difference,
$$\mathrm{se} = \sqrt{\frac{s_\mathrm{RWDTP}^2}{n_\mathrm{RWDTP}} + \frac{s_\mathrm{DTP\text{-}BC}^2}{n_\mathrm{DTP\text{-}BC}}},$$
with $s$ the standard deviation over fits and $n$ the number of fits. Return a DataFrame indexed by `dataset_id`
with the columns `gain` and `se`.

**Think first:** with three fits a cell, how large must a gain be before you would trust it? (With so few fits,
even two standard errors is an optimistic rule: the standard deviations themselves are rough.)
"""),
code(r"""
def check_gain(frame):
    assert frame is not None, "set your_gain first"
    cells = course_sets.groupby(["dataset_id", "algorithm"])["score"].agg(["mean", "var", "size"])
    rw, bc = cells.xs("rwdtp", level="algorithm"), cells.xs("dtp-bc", level="algorithm")
    expected = pd.DataFrame({"gain": rw["mean"] - bc["mean"], "se": np.sqrt(rw["var"] / rw["size"] + bc["var"] / bc["size"])})
    assert expected.notna().all().all(), "every course set needs at least two fits of each policy"
    frame = frame.loc[expected.index]
    assert np.allclose(frame["gain"], expected["gain"]), "gain: RWDTP's mean minus DTP-BC's, per dataset"
    assert np.allclose(frame["se"], expected["se"]), "se: the square root of the two variances of the mean, summed"
    clear = expected.index[expected["gain"].abs() > 2 * expected["se"]]
    print("correct; a gain beyond two standard errors on:", ", ".join(clear) or "none of the sets")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
your_gain = None  # your code
check_gain(your_gain)
"""),
code(r"""
# Worked solution
cells = course_sets.groupby(["dataset_id", "algorithm"])["score"].agg(["mean", "std", "size"])
rw, bc = cells.xs("rwdtp", level="algorithm"), cells.xs("dtp-bc", level="algorithm")
check_gain(pd.DataFrame({"gain": rw["mean"] - bc["mean"],
                         "se": np.sqrt(rw["std"] ** 2 / rw["size"] + bc["std"] ** 2 / bc["size"])}))
""", hidden=True),
md(r"""
### Exercise 2 · What the time buys

`results/speed.csv` ([lesson 10](10_speed.ipynb)) holds each method's training seconds and test score on hopper
expert-v1. Take the rows of its last run (the latest `date` of each algorithm). Return
`(ratio, gain)` for the best-scoring neural baseline: how many times RWDTP's fitting time it trained, and how
many points (our scale) it scored above RWDTP. Then look at `score_sem` (the standard error over the 50 test
episodes): is the best baseline clearly better than the runner-up?
"""),
code(r"""
speed = pd.read_csv(RESULTS / "speed.csv")
speed = speed[speed["dataset_id"] == "dtp/hopper/expert-v1"].sort_values("date").groupby("algorithm").tail(1)
speed.set_index("algorithm")[["fit_seconds", "gradient_steps", "score", "score_sem", "score_d4rl", "stopped"]]
"""),
code(r"""
def check_time(answer):
    assert answer is not None, "set your_time first"
    ratio, gain = answer
    table = speed.set_index("algorithm")
    best = table.drop(["rwdtp", "rcdtp"]).sort_values("score").iloc[-1]
    assert np.isclose(ratio, best["fit_seconds"] / table.loc["rwdtp", "fit_seconds"], rtol=1e-3), \
        "ratio: the best baseline's training seconds over RWDTP's fit seconds"
    assert np.isclose(gain, best["score"] - table.loc["rwdtp", "score"], atol=0.05), \
        "gain: that baseline's score minus RWDTP's"
    print(f"correct: {best.name} trained {ratio:.1f} times as long as RWDTP fitted and scored {gain:+.1f} points")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
your_time = None  # your code
check_time(your_time)
"""),
code(r"""
# Worked solution
table = speed.set_index("algorithm")
best = table.drop(["rwdtp", "rcdtp"]).sort_values("score").iloc[-1]
check_time((best["fit_seconds"] / table.loc["rwdtp", "fit_seconds"], best["score"] - table.loc["rwdtp", "score"]))
""", hidden=True),
md(r"""
## Takeaways
- Trees copy well: where the data hold one good behaviour, DTP-BC is as good as anything (Section 1).
- Return weighting is a *choice* among the data's actions: it helps exactly when the data mix good and bad
  behaviour, most of all with a sparse reward on goal-agnostic data (Section 2).
- Conditioning is only as good as the targets the data can back; ask for more and it fails (Section 3).
- No setting of the trees makes up for a skill or a signal the data lack (Section 3).

## Questions
1. Why is DTP-BC enough on expert data, and what would make it fail there?
2. The maze planner's segments never stay at the goal. How would you change the *data* so that RCDTP can ask
   for a long stay?
3. Which of the three failures in Section 3 could a critic (lesson 13) repair, and which not?
4. Our scores use our own references. When is a score of 100 on our scale worth less than 100 on D4RL's?

## Open questions to take further
- **Stitching.** Can a tree policy combine the good halves of two bad episodes? Build a dataset where only
  stitching reaches the goal, and test RWDTP, RCDTP and a critic-guided tree on it.
- **Targets per episode.** RCDTP uses one start target for every episode. Fit a second model that predicts the
  achievable return from the first state, and condition on that.
- **Which $p$?** Choose $p$ from the data alone (for example for an effective sample size you fix in advance) and
  compare with choosing it on validation episodes.
- **Trees and time.** The timestep is an input of RCDTP. What happens on a task whose episodes have no natural
  length?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
print(f"this run took {(time.perf_counter() - lesson_start) / 60:.1f} min")
"""),
]
write(sys.argv[1] if len(sys.argv) > 1 else str(Path(__file__).resolve().parents[2] / "notebooks") + "/" + "14_when_trees_work.ipynb", cells)
