import sys; from pathlib import Path; sys.path.insert(0, str(Path(__file__).resolve().parent))
from nbbuild import md, code, write

cells = [
md(r"""
# 14 · When trees work, and when they fail

**You need:** the lessons before this one, at least [01](01_cartpole_pendulum.ipynb),
[02](02_mujoco_locomotion.ipynb) and [05](05_maze2d.ipynb). **Run time:** under a minute (full and quick mode):
it reads the grids stored in `results/`, it fits nothing. **Next:** the open questions at the end.
Terms: [glossary](glossary.md). Scores and their ±: [how to read our numbers](reading_our_numbers.md).

**What you will learn**
- to read the course's evidence as a whole: where the two tree policies beat cloning the data, where they only
  match it, and where they fail;
- which property of the *data* decides each case, more than any setting of the trees;
- what is still open.

Every number below is computed in this notebook from the grid CSVs stored in `results/` (`dtp-course reproduce GRID`
writes them), so the sentences stay true when a grid is run again. Tables give the mean over a cell's fits;
`score_std_over_fits` (or `sd`) is the standard deviation over them, and each grid's own lesson says what the
fits are.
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
from dtp_course.envs.tracks import TRAIN_TRACK
from dtp_course.experiments import grids as experiment_grids, paper
from dtp_course.experiments.tables import beyond_noise, maze2d_support_plays, planned_rows, summarize_fits, unfinished_note
from dtp_course.speed import summarize_run

lesson_start = time.perf_counter()
RESULTS = REPO_ROOT / "results"


def grid(name):
    # one committed grid, with the cell's settings parsed and a short dataset name ("hopper medium"); a grid not run
    # yet reads as no rows, and the sections below say what is missing
    path = RESULTS / f"{name}.csv"
    frame = pd.read_csv(path) if path.exists() else pd.DataFrame(columns=[
        "key", "dataset_id", "algorithm", "seed", "block", "fit", "settings", "score", "score_d4rl", "score_sem",
        "episodes", "fit_seconds"])
    if name.endswith("_test") and name.replace("_", "-") in experiment_grids.GRIDS:   # only the cells the grid plays now
        frame = planned_rows(name.replace("_", "-"), frame)
    frame["settings"] = frame["settings"].map(json.loads)
    frame["dataset"] = frame["dataset_id"].str.split("/").str[1:].str.join(" ").str.replace(r"-v\d$", "", regex=True)
    return frame


def cells(frame, by=("dataset", "algorithm")):
    # per cell: mean and sd over its fits on both scales, the episodes' mean standard error, the number of fits
    return summarize_fits(frame, by=by).set_index(list(by))


names = ("table1_test", "maze2d_test", "adroit_test", "kitchen_test", "kitchen_mixed", "delayed_test",
         "p_sweep_test", "racecar_test")
grids = {name: grid(name) for name in names}
print({name: len(frame) for name, frame in grids.items()}, "rows")
incomplete_notes = {name: unfinished_note(name.replace("_", "-"), grids[name]) for name in ("table1_test", "maze2d_test")}
for note in filter(None, incomplete_notes.values()):
    display(Markdown(note + " The sections that read it say so again."))
"""),
md(r"""
Every grid here but one is a test-block grid of the held-out protocol: settings chosen on validation episodes,
then each cell fitted on three data (fit 0 as stored, fits 1-2 bootstrap resamples of the episodes) and played on
50 test episodes per fit. The exception is `kitchen_mixed` (Section 3): validation episodes, one fit, 20
episodes per cell. "Beyond the noise" below means a difference of two cell means larger than two standard errors
of that difference ($\mathrm{sd}/\sqrt{\text{fits}}$ for each cell). That test, in plain code, checked against
the package's `beyond_noise` on every pair of cells of one grid:
"""),
code(r"""
def beyond_noise_by_hand(a, b):
    # a, b: rows of a cells() table; True when a's mean exceeds b's by more than two standard errors of the gap
    se = np.hypot(a["score_std_over_fits"] / np.sqrt(a["fits"]), b["score_std_over_fits"] / np.sqrt(b["fits"]))
    return a["score"] - b["score"] > 2 * se


example = cells(grids["delayed_test"], by=("dataset", "algorithm", "rewards"))
pairs = [(i, j) for i in example.index for j in example.index if i != j]
assert all(beyond_noise_by_hand(example.loc[i], example.loc[j]) == beyond_noise(example.loc[i], example.loc[j])
           for i, j in pairs)
print(f"the same verdict on all {len(pairs)} ordered pairs of the delayed-reward grid's cells")
"""),
md(r"""

## Section 1 · Where the data already hold the answer

Where the data hold one good behaviour, a policy only has to copy: plain behaviour cloning with trees (DTP-BC,
$p = 0$) should get most of the way. How close it comes to return weighting is measured, not assumed. The $p$
sweep of [lesson 09](09_return_power_p.ipynb) measured it on walker2d; below, $p = 4$ (the course's locomotion
setting, fixed before this sweep) is set against $p = 0$, so no choice is made on these test episodes. The
smallest case is [lesson 01](01_cartpole_pendulum.ipynb)'s CartPole and Pendulum: its Results table sets RWDTP
and RCDTP beside the data's mean return (one fit each, fitted live; its ± are over test episodes only).

**Think first:** on which of the four walker2d datasets should $p$ matter most?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
sweep = grids["p_sweep_test"].assign(p=lambda f: f["settings"].map(lambda s: s["p"]))
by_p = cells(sweep, by=("dataset", "p"))
display(by_p["score"].unstack("p").round(1))    # mean over 3 fits, our scale
by_p["score_std_over_fits"].unstack("p").round(1)   # sd over the fits
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
lines, weighting_helps = [], {}
for dataset, rows in by_p.groupby(level="dataset"):
    rows = rows.droplevel("dataset")
    weighting_helps[dataset] = beyond_noise(rows.loc[4.0], rows.loc[0.0])
    lines.append(f"- *{dataset}*: $p = 4$ at **{rows.loc[4.0, 'score']:.1f}**, $p = 0$ at "
                 f"**{rows.loc[0.0, 'score']:.1f}**; $p = 4$ above beyond the noise: "
                 f"{'yes' if weighting_helps[dataset] else 'no'}")
helped = [d for d, yes in weighting_helps.items() if yes]
display(Markdown("\n".join(lines) + f"\n\nReturn weighting is ahead beyond the noise on **{len(helped)} of "
                 f"{len(weighting_helps)}** walker2d sets" + (f" ({', '.join(helped)})" if helped else "") + "."))
"""),
md(r"""
## Section 2 · Where weighting earns its keep: sparse rewards on goal-agnostic data

In the mazes of [lesson 05](05_maze2d.ipynb) the planner wanders between random cells; the reward pays only
for being at one fixed goal. Cloning would copy the wandering; return weighting could keep the samples that lead
to the goal. The verdicts below say whether it does. The paper's numbers and ours are both on D4RL's scale
(D4RL's maze2d references); `sd` tables follow the means.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
maze = grids["maze2d_test"].copy()
maze["method"] = np.where(maze["algorithm"] == "bc",
                          "bc-" + maze["settings"].map(lambda s: f"{100 * s.get('top', 1.0):.0f}"), maze["algorithm"])
maze_cells = cells(maze, by=("dataset", "method"))
maze_table = maze_cells["score_d4rl"].unstack("method").round(1)
paper_maze = pd.DataFrame(paper.MAZE2D, index=["maze2d umaze", "maze2d medium", "maze2d large"]).round(1)
display(maze_table.join(paper_maze.add_prefix("paper ")))
maze_cells["score_d4rl_std_over_fits"].unstack("method").round(1)   # sd over the fits, D4RL's scale
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
def maze_verdict(a, b):
    # (mazes where both cells have two or more fits, those where a is above b beyond the noise)
    both = [d for d in maze_table.index if (d, a) in maze_cells.index and (d, b) in maze_cells.index
            and min(maze_cells.loc[(d, a), "fits"], maze_cells.loc[(d, b), "fits"]) >= 2]
    return both, [d for d in both if beyond_noise(maze_cells.loc[(d, a)], maze_cells.loc[(d, b)])]


maze_verdicts = {(tree, rival): maze_verdict(tree, rival) for tree in ("rwdtp", "rcdtp")
                 for rival in ("dt", "bc-10", "dtp-bc") + (("rcdtp",) if tree == "rwdtp" else ())}
lines = [f"- {tree.upper()} above {rival} beyond the noise in **{len(wins)} of {len(both)}** mazes"
         for (tree, rival), (both, wins) in maze_verdicts.items() if both]
waiting = [f"{tree} against {rival}" for (tree, rival), (both, _) in maze_verdicts.items() if not both]
rw_over_rc = maze_verdicts[("rwdtp", "rcdtp")][1]
# Lesson 05's test of why (Section 6): the same test fits of RCDTP played as the grid plays them and with the
# return-to-go and timestep capped at what the data reach near the current state (D4RL's scale, mean over fits)
capped = {}
for maze in ("umaze", "medium", "large"):
    plays = maze2d_support_plays(maze, "test")
    if plays is not None:
        runs = plays.groupby("conditioning")["score_d4rl"].mean()
        capped[f"maze2d {maze}"] = (runs["as the grid"], runs["return and clock capped"])
narrowed = [m for m, (grid_play, cap) in capped.items() if cap > grid_play]
still_below = [m for m, (_, cap) in capped.items() if (m, "rwdtp") in maze_cells.index
               and cap < maze_cells.loc[(m, "rwdtp"), "score_d4rl"]]
support_line = ("; ".join(f"{m.split()[1]} {g:.1f} → {c:.1f} (RWDTP {maze_cells.loc[(m, 'rwdtp'), 'score_d4rl']:.1f})"
                          for m, (g, c) in capped.items()))
display(Markdown("\n".join(lines)
                 + (f"\n\nNot run yet: {', '.join(waiting)}." if waiting else "")
                 + (f"\n\n{incomplete_notes['maze2d_test']}" if incomplete_notes["maze2d_test"] else "")
                 + (f"\n\nRWDTP is ahead of RCDTP in {len(rw_over_rc)} mazes. Lesson 05, Section 4, tests why RCDTP "
                    "trails: its start target, its features, and how the planner's stream is cut into episodes; "
                    "Section 6 (\"Testing it\") asks it only for returns-to-go and timesteps the data reach from "
                    f"where it is. That raises RCDTP's mean in {len(narrowed)} of {len(capped)} mazes and leaves it "
                    f"below RWDTP's in {len(still_below)} of {len(capped)} (D4RL's scale, as the grid → capped: "
                    f"{support_line})."
                    if rw_over_rc else "")))
"""),
md(r"""
## Section 3 · Where trees fail

Three failures recur across the course, each a property of the data:

1. **The data never show the behaviour.** Our scripted Adroit pen demonstrator only holds the pen; trees on its
   data could only hold it too, because no weighting can find a skill that is not in the data. The pen row
   below is therefore fitted on the data of a SAC actor (the next cell prints how often it turns the pen;
   [lesson 03](03_adroit.ipynb), Section 5).
2. **The state does not say what comes next.** When kitchen *mixed* demonstrations do their subtasks in a random
   order, the same state leads to different parts in the data, and the observation does not tell which one is
   due ([lesson 04](04_franka_kitchen.ipynb), Section 6; the sentence under the table below compares a random
   with a fixed order).
3. **Asking for more than the data delivered.** RCDTP follows its target over only part of the data's returns
   and falls short well below the best of them ([lesson 01](01_cartpole_pendulum.ipynb) on Pendulum,
   [lesson 12](12_return_conditioning.ipynb) on locomotion; the last sentence of this section reads lesson 12's
   grid).
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
course_sets = grids["kitchen_test"][grids["kitchen_test"]["dataset_id"].isin(experiment_grids.KITCHEN_COURSE_IDS.values())]
kind = {dataset_id.split("/", 1)[1].replace("/", " ").rsplit("-v", 1)[0]: k
        for k, dataset_id in experiment_grids.KITCHEN_COURSE_IDS.items()}
kitchen = cells(course_sets).reset_index()
kitchen["paper"] = [paper.tree_score(paper.KITCHEN.get(kind.get(d)), a) for d, a in zip(kitchen["dataset"], kitchen["algorithm"])]
pen_run = json.loads((REPO_ROOT / "data" / "demonstrators" / "pen-sac.json").read_text())
print(f"the pen's SAC actor turns the pen in {pen_run['expert']['success_rate']:.0%} of "
      f"{pen_run['evaluation']['test_block']['episodes']} held-out episodes")
adroit = cells(grids["adroit_test"]).reset_index()
adroit_p = grids["adroit_test"].assign(p=lambda f: f["settings"].map(lambda s: s.get("p")))
adroit["p"] = [adroit_p[(adroit_p["dataset"] == d) & (adroit_p["algorithm"] == a)]["p"].iloc[0]
               for d, a in zip(adroit["dataset"], adroit["algorithm"])]
adroit["paper"] = [paper.tree_score(paper.ADROIT.get(d.split()[0]), a) for d, a in zip(adroit["dataset"], adroit["algorithm"])]
columns = ["dataset", "algorithm", "p", "score", "score_std_over_fits", "score_d4rl", "fits", "paper"]
display(pd.concat([kitchen.assign(p=np.nan), adroit])[columns].round(1))  # paper: D4RL's scale; kitchen's scales agree
adroit_cells = cells(grids["adroit_test"])
adroit_tasks = adroit["dataset"].unique()
adroit_helped = [d for d in adroit_tasks if beyond_noise(adroit_cells.loc[(d, "rwdtp")], adroit_cells.loc[(d, "dtp-bc")])]
display(Markdown(
    f"On the Adroit *expert* sets, RWDTP is above DTP-BC beyond the noise on **{len(adroit_helped)} of "
    f"{len(adroit_tasks)}**" + (f" ({', '.join(adroit_helped)})" if adroit_helped else "")
    + ". Where the chosen $p$ is 0 (column `p`), RWDTP *is* DTP-BC and the two rows agree."))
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
conditioning = grid("return_conditioning")
asked = conditioning[conditioning["algorithm"] == "rcdtp"].groupby(["dataset", "target"])["score"].mean()
display(Markdown(
    "RCDTP asked for the data's best episode return and for 1.25 times it (lesson 12's grid, test block, mean over "
    "fits, our scale): "
    + ", ".join(f"{d.split()[0]} **{asked[(d, 'x1')]:.1f}** → **{asked[(d, 'x1.25')]:.1f}**"
                for d in asked.index.get_level_values("dataset").unique())
    + "."))
"""),
md(r"""
## Section 4 · Zero-shot: unseen tracks, unseen goals

A fitted policy can meet what its data never showed in two ways. The goal can move through the observation:
[lesson 07](07_drone.ipynb)'s drone sees $z^\ast - z$, is fitted on flights to 1 m only and is flown to 0.8 and
0.6 m without refitting (its Section 5 prints the final error at each target, one fit per policy). Or the world
itself can change: the paper reports, in words and without a table of scores, RCDTP ahead of a Decision
Transformer when both, trained on one racecar track, drive tracks they never saw
([lesson 06](06_racecar.ipynb)). Ours, on the test block of each track:
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
race = cells(grids["racecar_test"], by=("track", "algorithm"))
display(race["score"].unstack("algorithm").round(1))
race["score_std_over_fits"].unstack("algorithm").round(1)   # sd over the fits
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
tracks = [t for t in race.index.get_level_values("track").unique() if t != TRAIN_TRACK]   # the unseen ones
ahead = [t for t in tracks if beyond_noise(race.loc[(t, "rcdtp")], race.loc[(t, "dt")])]
behind = [t for t in tracks if beyond_noise(race.loc[(t, "dt")], race.loc[(t, "rcdtp")])]
display(Markdown(f"On the unseen tracks, RCDTP ahead of DT beyond the noise on **{len(ahead)}** of {len(tracks)}"
                 + (f" ({', '.join(ahead)})" if ahead else "") + f", behind on **{len(behind)}**"
                 + (f" ({', '.join(behind)})" if behind else "") + "."))
"""),
md(r"""
## Section 5 · The paper's main table, on our data

Table 1 of the paper on our locomotion sets ([lesson 02](02_mujoco_locomotion.ipynb)), with the paper's numbers
on D4RL's data beside them. Both are on **D4RL's scale** here, so the bars say how strong a policy is in D4RL's
units. How strong our demonstrators are bounds what a policy fitted on their data is likely to show:
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
experts = {}
for robot in ("halfcheetah", "hopper", "walker2d"):
    run = json.loads((REPO_ROOT / "data" / "demonstrators" / f"{robot}-sac.json").read_text())
    experts[robot] = paper.d4rl_score(f"dtp/{robot}/expert-v1", [run["expert"]["return_mean"]])[0]
display(Markdown("Our expert demonstrators on D4RL's scale (100 = D4RL's expert): "
                 + ", ".join(f"{robot} **{score:.1f}**" for robot, score in experts.items()) + "."))
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
table1 = cells(grids["table1_test"])
wide = table1["score_d4rl"].unstack("algorithm")
wide["paper rwdtp"] = [paper.tree_score(paper.TABLE1.get(tuple(d.split())), "rwdtp") for d in wide.index]
wide["paper rcdtp"] = [paper.tree_score(paper.TABLE1.get(tuple(d.split())), "rcdtp") for d in wide.index]
sd = table1["score_d4rl_std_over_fits"].unstack("algorithm")
y = np.arange(len(wide))
fig, ax = plt.subplots(figsize=(7, 6))
ax.barh(y - 0.2, wide["rwdtp"], 0.4, xerr=sd["rwdtp"], capsize=2, color="tab:blue", label="RWDTP (ours)")
ax.barh(y + 0.2, wide["rcdtp"], 0.4, xerr=sd["rcdtp"], capsize=2, color="tab:orange", label="RCDTP (ours)")
ax.scatter(wide["paper rwdtp"], y - 0.2, marker="D", color="navy", label="paper RWDTP (D4RL data)", zorder=3)
ax.scatter(wide["paper rcdtp"], y + 0.2, marker="D", color="darkred", label="paper RCDTP (D4RL data)", zorder=3)
ax.set_yticks(y, wide.index)
ax.set(xlabel="normalized score, D4RL's scale (bars: mean over the fits run, 3 when complete; error bars: sd over "
              "fits)",
       title="Table 1: ours on our data, the paper's on D4RL's")
ax.legend(fontsize=8, loc="lower right")
wide.round(1)
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
above_expert = [f"{d} {a}" for d in wide.index for a in ("rwdtp", "rcdtp")
                if a in wide and wide.loc[d, a] > experts[d.split()[0]]]
replay = [d for d in wide.index if d.endswith("medium-replay") and "rwdtp" in wide and "dtp-bc" in wide
          and (d, "rwdtp") in table1.index and (d, "dtp-bc") in table1.index]
stitched = [d for d in replay if beyond_noise(table1.loc[(d, "rwdtp")], table1.loc[(d, "dtp-bc")])]
display(Markdown(
    f"Cells above their robot's demonstrator (D4RL's scale): **{len(above_expert)}**"
    + (f" ({', '.join(above_expert)})" if above_expert else "") + ". "
    "On **medium-replay**, a real replay buffer, RWDTP on D4RL's scale, ours against the paper's: "
    + ", ".join(f"{d.split()[0]} {wide.loc[d, 'rwdtp']:.1f} against "
                f"{paper.tree_score(paper.TABLE1.get((d.split()[0], 'medium-replay')), 'rwdtp'):.1f}" for d in replay)
    + f". RWDTP is above DTP-BC beyond the noise on {len(stitched)} of {len(replay)}"
    + (f" ({', '.join(stitched)})" if stitched else "") + "."
    + (f"\n\n{incomplete_notes['table1_test']}" if incomplete_notes["table1_test"] else "")))
"""),
md(r"""
## Section 6 · When the reward comes only at the end

[Lesson 08](08_delayed_rewards.ipynb) moved all of an episode's reward to its last step. With $\gamma = 1$ every
step's return-to-go becomes its episode's whole return: RWDTP then weighs each step by its episode's return, and
RCDTP is conditioned on a number that stays constant until the last step. DTP-BC ignores rewards, so its two
columns agree exactly: it is the control.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
delayed = cells(grids["delayed_test"], by=("dataset", "algorithm", "rewards"))
display(delayed["score"].unstack(["algorithm", "rewards"]).round(1))   # mean over 3 fits, our scale
display(delayed["score_std_over_fits"].unstack(["algorithm", "rewards"]).round(1))   # sd over the fits
kept = {a: [d for d in delayed.index.get_level_values("dataset").unique()
            if not beyond_noise(delayed.loc[(d, a, "original")], delayed.loc[(d, a, "delayed")])]
        for a in ("rwdtp", "rcdtp")}
n_sets = delayed.index.get_level_values("dataset").nunique()
display(Markdown(
    f"With the reward delayed, RWDTP stays within the noise of its score on the original rewards on "
    f"**{len(kept['rwdtp'])} of {n_sets}** hopper sets, RCDTP on **{len(kept['rcdtp'])} of {n_sets}**; on the "
    "others it scores lower beyond the noise (the paper, on D4RL's data with delayed rewards, "
    "RWDTP / RCDTP: " + ", ".join(f"{k} {v[0]:.1f} / {v[1]:.1f}" for k, v in paper.DELAYED.items()) + ")."))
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
    fit_stats = course_sets.groupby(["dataset_id", "algorithm"])["score"].agg(["mean", "var", "size"])
    rw, bc = fit_stats.xs("rwdtp", level="algorithm"), fit_stats.xs("dtp-bc", level="algorithm")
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
fit_stats = course_sets.groupby(["dataset_id", "algorithm"])["score"].agg(["mean", "std", "size"])
rw, bc = fit_stats.xs("rwdtp", level="algorithm"), fit_stats.xs("dtp-bc", level="algorithm")
check_gain(pd.DataFrame({"gain": rw["mean"] - bc["mean"],
                         "se": np.sqrt(rw["std"] ** 2 / rw["size"] + bc["std"] ** 2 / bc["size"])}))
""", hidden=True),
md(r"""
### Exercise 2 · What the time buys

`results/speed.csv` ([lesson 10](10_speed.ipynb)) holds each method's training seconds and test score on hopper
expert-v1. The cell below keeps its latest run (the largest `run` id) and averages each method over that run's
fits (`fits` rows each). Return `(ratio, gain)` for the best-scoring neural baseline: how many times RWDTP's
fitting time it trained, and how many points (our scale) it scored above RWDTP. Then look at `score se` (the
standard error of the mean: over the fits, or over one fit's 50 test episodes where there is one fit): is the best
baseline clearly better than the runner-up?
"""),
code(r"""
speed = pd.read_csv(RESULTS / "speed.csv")
run, speed = summarize_run(speed[speed["dataset_id"] == "dtp/hopper/expert-v1"])   # the latest run, over its fits
print("run", run)
speed[["fits", "fit_seconds", "gradient_steps", "score", "score se", "score_d4rl", "stopped"]].round(2)
"""),
code(r"""
def check_time(answer):
    assert answer is not None, "set your_time first"
    ratio, gain = answer
    table = speed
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
table = speed
best = table.drop(["rwdtp", "rcdtp"]).sort_values("score").iloc[-1]
check_time((best["fit_seconds"] / table.loc["rwdtp", "fit_seconds"], best["score"] - table.loc["rwdtp", "score"]))
""", hidden=True),
md(r"""
## Takeaways
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
maze_rw = maze_verdicts[("rwdtp", "dtp-bc")]
race_line = (f"Zero-shot, RCDTP was ahead of the Decision Transformer on {len(ahead)} and behind on {len(behind)} "
             f"of the {len(tracks)} unseen racecar tracks (Section 4)")
display(Markdown("\n".join([
    f"- Return weighting is a *choice* among the data's actions. Here it beat cloning (DTP-BC) beyond the noise on "
    f"{len(helped)} of {len(weighting_helps)} walker2d sets (Section 1), {len(maze_rw[1])} of {len(maze_rw[0])} "
    f"mazes (Section 2) and {len(adroit_helped)} of {len(adroit_tasks)} Adroit expert sets (Section 3): a gain on "
    "some sets and none beyond the noise on others, and which is which is measured, not foreseen (Section 1 and "
    "lesson 09 show walker2d's).",
    "- Conditioning is only as good as the targets the data can back; asking for more than the data's best "
    "gains little (Section 3, last sentence).",
    "- No setting of the trees makes up for a skill or a signal the data lack (Section 3).",
    f"- {race_line}; on Table 1, {len(stitched)} of {len(replay)} medium-replay sets show RWDTP above cloning "
    "(Section 5).",
    f"- A reward moved to the episode's end left RWDTP within the noise of its original score on "
    f"{len(kept['rwdtp'])} of {n_sets} hopper sets and RCDTP on {len(kept['rcdtp'])} (Section 6)."])))
"""),
md(r"""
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
  achievable return from the first state, and condition on that. Lesson 05's cap at the highest return-to-go
  near the current position is the crudest such model: can a smoother one do better, and make the fits agree?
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
