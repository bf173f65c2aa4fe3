import sys; from pathlib import Path; sys.path.insert(0, str(Path(__file__).resolve().parent))
from nbbuild import md, code, write

cells = [
md(r"""
# 05 · Maze2d: sparse rewards, and are tree policies only as good as behaviour cloning?

**You need:** [02 · MuJoCo locomotion](02_mujoco_locomotion.ipynb). **Run time:** about 2 minutes in full mode on
a 2-core CPU with the umaze dataset on disk, and a few more to make it on first use (quick mode under a minute);
the last cell prints this run's. **Next:** [06 · Racecar](06_racecar.ipynb). Terms: [glossary](glossary.md). Scores and their ±:
[how to read our numbers](reading_our_numbers.md).

**What you will learn**
- how D4RL's maze2d data were made (a planner driving a point mass to random goals in one continuing stream,
  rewarded only near a *fixed* evaluation goal) and how this course rebuilds them, at D4RL's sizes, on
  gymnasium-robotics' PointMaze;
- how a continuing stream becomes episodes (D4RL ends one each time the planner reaches its target), and why
  that cut decides returns, returns-to-go and what RCDTP can be asked for;
- why a discount turns a sparse reward into weights that point at the goal (RWDTP);
- why a return-conditioned tree saturates in its return-to-go: at one state and time every target at or above
  its highest split acts the same, and a larger start target only stays there for more rewards (RCDTP);
- whether the trees beat behaviour cloning (trees with $p = 0$, and neural BC on the top 10 % and on all
  episodes) and a Decision Transformer, under the held-out protocol.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
import time

from dtp_course.config import quick_mode

lesson_start = time.perf_counter()
print("mode:", "quick (DTP_QUICK=1: 10 evaluation lengths of data per maze, 2 evaluation episodes)" if quick_mode()
      else "full")
"""),
md(r"""
## Setup
"""),
code(r"""
import json

import gymnasium as gym
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from IPython.display import Markdown, display

from dtp_course import RCDTP, RWDTP, evaluate, load_dataset, plots
from dtp_course.config import REPO_ROOT, pick
from dtp_course.demonstrators import maze2d
from dtp_course.experiments import grids, paper
from dtp_course.experiments.grid import BLOCKS, start_target
from dtp_course.experiments.tables import (beyond_noise, maze2d_support_path, maze2d_support_plays, summarize_fits,
                                           unfinished, unfinished_note)
from dtp_course.returns import discounted_returns, return_weights, returns_to_go

RESULTS = REPO_ROOT / "results"
VALIDATION_SEED, TEST_SEED = BLOCKS["validation"][0], BLOCKS["test"][0]
EPISODES = pick(10, 2)   # live evaluations; the grid uses 20 validation and 50 test episodes per fit
"""),
md(r"""
## Section 1 · The task: reach one fixed goal, rewarded only when there

D4RL's maze2d (Fu et al., 2020) is a point mass (a ball pushed by a 2-D force in $[-1, 1]^2$) in three mazes.
The reward is **sparse**: $r_t = 1$ on every step the ball is within 0.45 m of the maze's goal, 0 otherwise; an
evaluation episode never ends early (300 steps in umaze, 600 in medium, 800 in large), so its return counts the
steps spent at the goal. The goal is fixed per maze and **not part of the observation** $(x, y, v_x, v_y)$.
"""),
code(r"""
# NBVAL_CHECK_OUTPUT
env = gym.make(maze2d.ENV_IDS["umaze"])
observation, _ = env.reset(seed=0)
print(env.spec.id, "| observation:", maze2d.OBSERVATION_NAMES, "| action:", env.action_space)
print({maze: maze2d.EPISODE_STEPS[maze] for maze in maze2d.MAZES}, "steps per evaluation episode")
print("goal cells (row, col):", maze2d.GOAL_CELLS)
"""),
md(r"""
### The planner, in plain code

The demonstrator is D4RL's: a **breadth-first search over maze cells** gives, for each cell, the neighbour one
step closer to the target, and a **PD controller** pushes the ball towards the centre $c$ of that next cell,

$$a = \operatorname{clip}\bigl(10\,(c - p) - v,\; -1,\; 1\bigr),$$

with $p$ the position and $v$ the velocity. In the target cell, $c$ is the target itself, so the ball stops there.
"""),
code(r"""
# NBVAL_CHECK_OUTPUT
towards_goal = maze2d.next_cells("umaze", maze2d.GOAL_CELLS["umaze"])  # cell -> next cell on the way
print(towards_goal)


def planner_action(observation, maze="umaze", target=maze2d.GOAL_CELLS["umaze"]):
    position, velocity = observation[:2], observation[2:]
    step = maze2d.next_cells(maze, target)[maze2d.cell_of(maze, position)]
    return np.clip(10.0 * (maze2d.cell_centre(maze, step) - position) - 1.0 * velocity, -1.0, 1.0)


print(planner_action(observation).round(3), maze2d.MazePlanner("umaze")(observation).round(3))
"""),
md(r"""
## Section 2 · One continuing stream, cut into episodes

As in D4RL, the data are **one long run**: the noisy planner (action noise std 0.5) drives to a random target
cell; within 0.25 m of its centre it draws a new one, and so on, never resetting. The reward is the env's, for
the *fixed evaluation goal*, so the stream earns reward only when a random target leads the ball through it.

D4RL's generation script ends an episode each time the planner reaches its target, or after the evaluation
length (300 / 600 / 800 steps) without reaching one; so does `dtp/maze2d/<maze>-v2` (our planner counts a
target reached within 0.25 m of its centre, D4RL's within 0.1 m). Each episode then has one
target, and returns and returns-to-go restart at every episode. The sets hold D4RL's sizes: 1M, 2M and 4M steps
(quick mode: 10 evaluation lengths). Only umaze is loaded here; the other two are read from the grid in
Section 6. (`-v1` is the same stream cut into fixed 300 / 600 / 800-step segments; Section 4 compares the two.)

**Think first:** the planner reaches every target it is given. Will behaviour cloning on this stream go to the
evaluation goal?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
start = time.perf_counter()
data = load_dataset("dtp/maze2d/umaze-v2")
returns = data.episode_returns()
lengths = np.bincount(np.cumsum(data.episode_starts) - 1)
print(f"{data}  (ready in {time.perf_counter() - start:.0f} s)")
print(f"episodes: {len(returns):,}, {lengths.mean():.0f} steps on average, the longest {lengths.max()} (the cut "
      f"stops one at {maze2d.EPISODE_STEPS['umaze']}); with any reward: {np.mean(returns > 0):.0%}; the best "
      f"{returns.max():.0f} steps at the goal; references: random {data.ref_min_score:.1f}, planner "
      f"{data.ref_max_score:.1f} steps at the goal (in a {maze2d.EPISODE_STEPS['umaze']}-step evaluation episode)")

# Where do the rewarded episodes start and end? The reward circle (0.45 m) is wider than the 0.25 m at which the
# planner counts its target reached, so an episode aimed at the goal ends a few rewarded steps after entering it.
goal = maze2d.cell_centre("umaze", maze2d.GOAL_CELLS["umaze"])
first_step = np.flatnonzero(data.episode_starts)
last_step = np.append(first_step[1:], len(data)) - 1
starts_at_goal = np.linalg.norm(data.observations[first_step, :2] - goal, axis=1) < 0.45
ends_at_goal = np.linalg.norm(data.next_observations[last_step, :2] - goal, axis=1) < maze2d.REACHED
best20 = np.argsort(-returns, kind="stable")[:20]
print(f"episodes that end at the goal (its target was the goal): {ends_at_goal.sum():,}, returns at most "
      f"{returns[ends_at_goal].max():.0f}; of the 20 best episodes, {starts_at_goal[best20].sum()} start inside the "
      f"reward circle (where the previous episode reached the goal); episodes that start there hold "
      f"{returns[starts_at_goal].sum() / returns.sum():.0%} of all rewarded steps")
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
episodes = list(data.iter_episodes())
shown = list(np.argsort(-returns, kind="stable")[:2]) + [int(np.flatnonzero(returns == 0)[0])]
fig, axes = plt.subplots(1, 2, figsize=(9, 4))
plots.maze_paths("umaze", [episodes[i][0][:, :2] for i in shown], ax=axes[0],
                 labels=[f"episode {i}, return {returns[i]:.0f}" for i in shown],
                 title="umaze data: the two best episodes and one without reward")
plots.episode_returns(data, ax=axes[1],
                      title="umaze: return of each episode\n(dashed: 300-step evaluation episodes, not comparable)")
fig.tight_layout()
"""),
md(r"""
## Section 3 · RWDTP: where a discounted sparse reward puts the weight

RWDTP weights sample $n$ by its discounted return $R_n = \sum_{k \ge n} \gamma^{k-n} r_k$, summed to the end of
its episode, min-max scaled and raised to a power: $w_n = \tilde R_n^{\,p}$. With a sparse reward, $R_n$ is large
only when goal steps follow *soon* after step $n$ within the same episode: "soon" is about $1 / (1 - \gamma)$
steps (100 for $\gamma = 0.99$), but an episode here is shorter than that on average (Section 2), so the cut
limits the horizon as much as $\gamma$ does. The map shows where the weight lies.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
w = return_weights(discounted_returns(data.rewards, data.episode_starts, gamma=0.99), p=1.0)
heavy = w > 0.01
fig, ax = plt.subplots(figsize=(5, 4))
ax.scatter(data.observations[~heavy, 0], data.observations[~heavy, 1], s=1, color="lightgray", label="weight ≤ 0.01")
ax.scatter(data.observations[heavy, 0], data.observations[heavy, 1], s=2, c=w[heavy], cmap="viridis",
           label="weight > 0.01 (colour = weight)")
ax.scatter(*maze2d.cell_centre("umaze", maze2d.GOAL_CELLS["umaze"]), marker="*", s=250, color="red", label="goal")
ax.set(xlabel="x (m)", ylabel="y (m)", title="umaze, γ = 0.99, p = 1: where the weight lies")
ax.legend(fontsize=7, loc="lower left")
in_goal_start = np.repeat(starts_at_goal, lengths)            # each step: does its episode start at the goal?
w8 = return_weights(discounted_returns(data.rewards, data.episode_starts, gamma=0.99), p=8.0)
print(f"{np.mean(heavy):.1%} of {len(w):,} samples weigh more than 0.01; episodes that start at the goal hold "
      f"{w[in_goal_start].sum() / w.sum():.0%} of the weight at p = 1 and {w8[in_goal_start].sum() / w8.sum():.0%} "
      "at p = 8")
"""),
md(r"""
## Section 4 · RCDTP: the return-to-go saturates, the countdown does not

RCDTP fits $\pi(s_t, \hat R_t, t) \approx a_t$ with the undiscounted return-to-go $\hat R_t$ of the episode.
At run time the target starts at $\hat R_0$ and falls by each reward. A tree splits each feature at thresholds
it saw in the data (a value below a threshold goes one way, any other the other), so for **every** $\hat R$ at or
above the highest threshold $h$ on the return-to-go it takes the same branch: at one state and timestep, asking for 2× or 5× the best episode gives exactly the same action
(Exercise 2 checks it). The ask still matters through the countdown. A start target $\hat R_0$ stays above $h$
for the first $\hat R_0 - h$ rewards, so a larger one keeps the policy acting as asked for the most for longer,
before it falls to targets the data hold. The same holds for the clock: $t$ counts the steps since the planner took its target, at most
the longest episode (Section 2), while an evaluation episode runs to 300; past that, $t$ too lies above every
split.

**Think first:** even the best umaze episode spends only a few dozen steps at the goal (the print below gives
how many), far fewer than a 300-step evaluation episode could. Should a start target of 5× the best episode earn
more than one of 2×, if both act the same at the start? What will RCDTP do once its target is used up?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
rcdtp = RCDTP(n_estimators=pick(1000, 50), max_depth=6, max_bin=64, seed=0, verbose=False).fit(data)
trees = rcdtp.model_.get_booster().trees_to_dataframe()
rtg_feature = f"f{data.observations.shape[1]}"          # features: x, y, vx, vy, RTG, t
highest_split = trees.loc[trees["Feature"] == rtg_feature, "Split"].max()
if np.isnan(highest_split):      # possible with few trees (quick mode): no tree split on the return-to-go
    highest_split = float(returns.max())
print("RCDTP settings:", rcdtp.get_params())
print(f"RCDTP fitted in {rcdtp.fit_time_:.0f} s; best episode return {returns.max():.0f} "
      f"(steps at the goal, of a {maze2d.EPISODE_STEPS['umaze']}-step evaluation episode); "
      f"highest split on the return-to-go {highest_split:.1f}")
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
rules = ("q50", "q90", "q100", "q100+100", "q100+200", "q100+400")
rows = []
for rule in rules:
    target = start_target(data, rule)
    result = evaluate(rcdtp, data, episodes=EPISODES, seed=VALIDATION_SEED, target_return=target, progress=False)
    rows += [{"rule": rule, "target": target, "achieved": r} for r in result.returns]
targets = pd.DataFrame(rows)
ax = plots.target_vs_achieved(targets.assign(policy="RCDTP"), title="umaze, validation episodes: asked vs achieved")
ax.axvline(highest_split, color="tab:red", linestyle=":", label="highest split on the return-to-go")
ax.legend(fontsize=7)
by_rule = targets.groupby("rule", sort=False).agg(target=("target", "mean"), achieved=("achieved", "mean"),
                                                  se=("achieved", "sem")).round(1)
by_rule   # achieved: mean return over the validation episodes; se: its standard error over those episodes
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
above_split = by_rule[by_rule["target"] >= highest_split]   # a tree sends a value equal to a split up, as above it
low_ask, high_ask = above_split.iloc[0], above_split.iloc[-1]
gap = high_ask["achieved"] - low_ask["achieved"]
gap_noise = 2 * np.hypot(high_ask["se"], low_ask["se"])
larger_earned = len(above_split) > 1 and gap > gap_noise
beat_data = by_rule["achieved"].max() > returns.max()
display(Markdown(
    f"{len(above_split)} of the {len(by_rule)} targets lie at or above the highest split ({highest_split:.1f}): asked "
    + ", ".join(f"{row['target']:.0f}" for _, row in above_split.iterrows()) + ", they achieved "
    + ", ".join(f"{row['achieved']:.1f} ± {row['se']:.1f}" for _, row in above_split.iterrows())
    + f" ({EPISODES} episodes each, ± one standard error). From {low_ask['target']:.0f} to "
    f"{high_ask['target']:.0f} the achieved return moved by {gap:+.1f}, "
    + ("beyond" if abs(gap) > gap_noise else "within") + " two standard errors of the difference. "
    + ("The trees take the same branches at the start for all of them; that the larger target earned more fits "
       "the countdown: it stays above the split for more rewards. " if larger_earned else
       "At the start the trees take the same branches for all of them, and here the countdown did not separate "
       "them beyond the noise. ")
    + f"The best episode of the data earns {returns.max():.0f} steps at the goal, where a "
    f"{maze2d.EPISODE_STEPS['umaze']}-step evaluation episode could earn nearly all of its steps"
    + (f"; the best target here achieved {by_rule['achieved'].max():.1f}, more than any episode of the data: an "
       "evaluation episode does not end when the ball arrives, as the data's episodes do, so staying longer earns "
       "more. Section 2 printed where the data's best episodes start." if beat_data else
       "; no target here achieved more than that. Section 2 printed where the data's best episodes start.")))
"""),
md(r"""
### What else separates RCDTP from RWDTP? Four suspects, measured

Cut into fixed 300-step segments (`umaze-v1`), the same stream leaves RCDTP far behind RWDTP. Three variants of
RCDTP, each fitted once on `umaze-v1` and played on the validation episodes (the script
`dev/experiments/maze2d_rcdtp_variants.py` wrote the table, with each fit's seconds; it is read here):

- **no clock**: the timestep feature held at 0 in the fit and in play. A segment is a fixed-length cut of one
  stream, so its clock says nothing about where the ball is;
- **RWDTP's trees**: 100 trees of depth 11 instead of 1000 of depth 6;
- **discounted**: conditioned on the discounted return ahead (RWDTP's $\gamma$), the target updated as
  $G \leftarrow (G - r)/\gamma$, because RWDTP's weights discount and RCDTP's return-to-go does not.

**Think first:** which of the three do you expect to close the gap to RWDTP?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
variants = pd.read_csv(RESULTS / "maze2d_rcdtp_variants.csv")
display(variants[["variant", "target", "score", "score_sem", "fit_seconds"]])
first = variants.groupby("variant", sort=False).first()     # each variant at its first start target
base = first.loc["rcdtp"]
rwdtp_row = first[first.index.str.startswith("rwdtp")].iloc[0]


def versus(row):
    # one fit each: the gap against two standard errors (over episodes) of the difference
    gap, se = row["score"] - base["score"], np.hypot(row["score_sem"], base["score_sem"])
    return ("within the noise" if abs(gap) <= 2 * se else
            "above it beyond the noise" if gap > 0 else "below it beyond the noise")


lines = [f"- **{name}** ({row['target']}): {row['score']:.1f} ± {row['score_sem']:.1f} against RCDTP's "
         f"{base['score']:.1f} ± {base['score_sem']:.1f}, {versus(row)}"
         for name, row in first.iterrows() if name.startswith("rcdtp,")]
display(Markdown("\n".join(lines) + f"\n\nRWDTP on the same episodes: **{rwdtp_row['score']:.1f}** ± "
                 f"{rwdtp_row['score_sem']:.1f}. Score ± standard error over the validation episodes of one fit."))
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
closes = [name for name, row in first.iterrows() if name.startswith("rcdtp,")
          and row["score"] >= rwdtp_row["score"] - 2 * np.hypot(row["score_sem"], rwdtp_row["score_sem"])]
display(Markdown(
    f"Variants within two standard errors of RWDTP: {', '.join(closes)}." if closes else
    "None of the three comes within two standard errors of RWDTP."))
"""),
md(r"""
The fourth suspect is **the cut**. In a fixed-length segment the return-to-go counts goal visits of several
random targets. Cut where the planner reaches its target, as D4RL's script cuts it, an episode has one target
and its return counts only the goal visits before that target is reached: an episode aimed at the goal ends a few
rewarded steps after entering the reward circle, and the largest returns belong to episodes that start at the goal
and earn while they leave it (Section 2's print). `dev/experiments/maze2d_segments.py` rebuilt the stream, cut it
both ways and fitted each cut, on umaze and medium, with the candidates of the fixed-length grid (RWDTP
$\gamma \in \{0.99, 0.9975\}$, $p \in \{4, 8\}$; RCDTP `q100` to `q100+400`) plus RWDTP $\gamma = 0.99$,
$p = 1$ and RCDTP's `q100+800`, one fit each, on the validation episodes. Best candidate per cut and policy:

**Think first:** which policy should the cut change more, and why?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
cuts = pd.concat([pd.read_csv(f) for f in sorted(RESULTS.glob("maze2d_segments*.csv"))], ignore_index=True)
cuts["maze"] = cuts["dataset_id"].str.split("/").str[2].str.rsplit("-", n=1).str[0]
cuts["setting"] = cuts["policy"].str.split(" ", n=1).str[1].fillna(cuts["target"])
cuts["policy"] = cuts["policy"].str.split(" ").str[0]
best_cut = cuts.loc[cuts.groupby(["maze", "cut", "policy"], sort=False)["score"].idxmax()]
display(best_cut[["maze", "cut", "policy", "setting", "score", "score_sem", "segments", "segments_with_reward"]]
        .rename(columns={"segments": "episodes in the data", "segments_with_reward": "share with reward"}))


def cut_line(maze):
    rows = best_cut[best_cut["maze"] == maze].set_index(["cut", "policy"])
    fixed, arrivals = [c for c in rows.index.get_level_values("cut").unique()]
    gap = {c: rows.loc[(c, "rwdtp"), "score"] - rows.loc[(c, "rcdtp"), "score"] for c in (fixed, arrivals)}
    noise = {c: 2 * np.hypot(rows.loc[(c, "rwdtp"), "score_sem"], rows.loc[(c, "rcdtp"), "score_sem"])
             for c in (fixed, arrivals)}
    moved = {a: rows.loc[(arrivals, a), "score"] - rows.loc[(fixed, a), "score"] for a in ("rcdtp", "rwdtp")}
    moved_noise = {a: 2 * np.hypot(rows.loc[(arrivals, a), "score_sem"], rows.loc[(fixed, a), "score_sem"])
                   for a in ("rcdtp", "rwdtp")}
    word = {a: "beyond" if abs(moved[a]) > moved_noise[a] else "within" for a in moved}
    return (f"- **{maze}**: RCDTP {rows.loc[(fixed, 'rcdtp'), 'score']:.1f} → "
            f"**{rows.loc[(arrivals, 'rcdtp'), 'score']:.1f}** ({word['rcdtp']} the noise), RWDTP "
            f"{rows.loc[(fixed, 'rwdtp'), 'score']:.1f} → **{rows.loc[(arrivals, 'rwdtp'), 'score']:.1f}** "
            f"({word['rwdtp']} the noise), fixed length → at arrivals; RWDTP's lead "
            f"{gap[fixed]:.1f} ({'beyond' if gap[fixed] > noise[fixed] else 'within'} the noise) → {gap[arrivals]:.1f} "
            f"({'beyond' if gap[arrivals] > noise[arrivals] else 'within'} the noise)")


display(Markdown("\n".join(cut_line(m) for m in best_cut["maze"].unique())
                 + f"\n\nBest of the candidates on the same {int(cuts['episodes'].max())} validation episodes, so read "
                   "them as upper estimates; "
                   "the noise is two standard errors (over episodes) of the difference. The course's maze2d sets "
                   "(`-v2`) are cut as D4RL cuts its data, at the planner's arrivals, and Sections 5 and 6 use them; "
                   "Section 6 also sets the two cuts side by side under the protocol."))
"""),
md(r"""
## Section 5 · Settings chosen on validation episodes

`dtp-course reproduce maze2d-validation` tried RWDTP with $\gamma \in \{0.99, 0.9975\}$ and $p \in \{1, 4, 8\}$,
and RCDTP started at the best episode's return and at 2×, 3× and 5× it (`q100`, `q100+100`, `q100+200`,
`q100+400`: the best plus 100 %, 200 % and 400 % of the returns' range; the worst episode earns 0, so the range is
the best return), 20 validation episodes each, on the `-v2` sets. The arrivals rows of Section 4's table of cuts
come from the same data and the same validation episodes: where a candidate appears in both, its score is the
same number; `q100+800` appears only there, because the grid does not offer it.
"""),
code(r"""
validation = pd.read_csv(RESULTS / "maze2d_validation.csv")
validation = validation[validation["dataset_id"].isin(grids.maze2d_ids())]
validation["candidate"] = [json.loads(k).get("target") or f"γ = {json.loads(k)['gamma']}, p = {json.loads(k)['p']:.0f}"
                           for k in validation["key"]]
validation["maze"] = validation["dataset_id"].str.split("/").str[2].str.rsplit("-", n=1).str[0]
validation.pivot_table(index=["algorithm", "candidate"], columns="maze", values="score", sort=False).round(1)
"""),
md(r"""
## Section 6 · All three mazes under the protocol, beside the paper

`dtp-course reproduce maze2d-test --seeds 0 1 2` fitted each chosen setting on three datasets (fit 0 as stored,
fits 1-2 bootstrap resamples of the episodes) and played 50 test episodes per fit. Neural BC on the top 10 % and
on all episodes, and the Decision Transformer, trained until their validation score stopped improving for 5
checks or 20 minutes had passed. The paper's numbers are on D4RL's data (quoted, not re-run); ours are on
D4RL's scale too (D4RL's maze2d references).
"""),
code(r"""
path = RESULTS / "maze2d_test.csv"
test = pd.read_csv(path) if path.exists() else pd.DataFrame(columns=[
    "key", "dataset_id", "algorithm", "seed", "block", "fit", "settings", "score", "score_d4rl", "score_sem",
    "episodes", "fit_seconds", "curve"])
test = test[test["dataset_id"].isin(grids.maze2d_ids())]
if test.empty:
    print("The test grid has not been run yet: dtp-course reproduce maze2d-test --seeds 0 1 2")
test["method"] = [f"bc-{round(100 * json.loads(s)['top'])}" if a == "bc" else a
                  for a, s in zip(test["algorithm"], test["settings"])]
table = summarize_fits(test, by=("dataset_id", "method"))
table["maze"] = table["dataset_id"].str.split("/").str[2].str.rsplit("-", n=1).str[0]
table["paper (D4RL scale)"] = [paper.MAZE2D.get(m, (np.nan,) * 3)[list(maze2d.MAZES).index(z)]
                  for m, z in zip(table["method"], table["maze"])]
still_running = unfinished_note("maze2d-test", test)   # "" once the grid is complete
if still_running:
    display(Markdown(still_running))
# mean over fits, sd over fits, mean standard error over a fit's 50 episodes; on our scale and on D4RL's
table.set_index(["maze", "method"])[["score", "score_std_over_fits", "score_sem", "score_d4rl",
                                      "score_d4rl_std_over_fits", "paper (D4RL scale)", "fits"]].round(1)
"""),
md(r"""
The same protocol on the fixed-length cut of the same stream (`dtp-course reproduce maze2d-v1-test`, trees only),
D4RL's scale, mean over the fits run (3 when complete): what the cut changes under the protocol.
"""),
code(r"""
v1_test = pd.read_csv(RESULTS / "maze2d_v1_test.csv")
v1 = summarize_fits(v1_test[v1_test["algorithm"].isin(["rwdtp", "rcdtp", "dtp-bc"])], by=("dataset_id", "algorithm"))
v1["maze"] = v1["dataset_id"].str.split("/").str[2].str.rsplit("-", n=1).str[0]
v2 = table.rename(columns={"method": "algorithm"})
both_cuts = pd.concat([v1.assign(cut="fixed length (v1)"), v2[v2["algorithm"].isin(["rwdtp", "rcdtp", "dtp-bc"])]
                       .assign(cut="at arrivals (v2)")])
both_cuts.pivot_table(index=["maze", "algorithm"], columns="cut", values="score_d4rl", sort=False).round(1)
"""),
code(r"""
fig, ax = plt.subplots(figsize=(7, 4))
budgets = test[test["method"].isin(["bc-10", "bc-100", "dt"]) & (test["fit"] == 0)]
budgets = budgets[budgets["curve"].notna()] if "curve" in budgets else budgets.iloc[0:0]
for (method, maze), rows in budgets.groupby(["method", "dataset_id"]):
    curve = pd.DataFrame(json.loads(rows.iloc[0]["curve"]))
    ax.plot(curve["train_seconds"], curve["score"], marker=".", label=f"{method}, {maze.split('/')[2].rsplit('-', 1)[0]}")
trees = validation.loc[validation.groupby(["dataset_id", "algorithm"])["score"].idxmax()]
for _, row in trees.iterrows():
    ax.scatter(row["fit_seconds"], row["score"], marker="s" if row["algorithm"] == "rwdtp" else "D", s=50,
               zorder=3, label=f"{row['algorithm']}, {row['maze']}")
ax.set_xscale("log")
ax.set(xlabel="training seconds (log scale)", ylabel="validation score (our scale)",
       title="Score against training time (fit 0; validation episodes: 10 per check for BC, 5 for DT, 20 for trees)")
ax.legend(fontsize=6, ncol=2);
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
scores = table.pivot_table(index="maze", columns="method", values="score", sort=False)
cells = table.set_index(["maze", "method"])


def above(a, b, maze):
    # the gap of the two fit means against two standard errors of that difference (sd / sqrt(fits) for each)
    return beyond_noise(cells.loc[(maze, a)], cells.loc[(maze, b)])


def compare(tree, rival):
    # (mazes where both cells have at least 2 fits, mazes where the tree is above beyond the noise)
    both = [m for m in maze2d.MAZES if (m, tree) in cells.index and (m, rival) in cells.index
            and min(cells.loc[(m, tree), "fits"], cells.loc[(m, rival), "fits"]) >= 2]
    return both, [m for m in both if above(tree, rival, m)]


verdicts = {(tree, rival): compare(tree, rival) for tree in ("rwdtp", "rcdtp")
            for rival in ("dt", "bc-10", "bc-100", "dtp-bc") + (("rcdtp",) if tree == "rwdtp" else ())}
lines = [f"- {tree} above {rival} by more than two standard errors of the difference on {len(wins)} of "
         f"{len(both)} mazes" + (f" ({', '.join(wins)})" if wins else "")
         for (tree, rival), (both, wins) in verdicts.items() if both]
waiting = [f"{tree} against {rival}" for (tree, rival), (both, _) in verdicts.items() if len(both) < 3]
display(Markdown("\n".join(lines) + ("\n\nNot on every maze yet (cells still to run): " + ", ".join(waiting)
                                     if waiting else "")))
"""),
md(r"""
### One fit or three? RCDTP and the episodes it is fitted on

The test grid's fits 1 and 2 are bootstrap resamples of the episodes: drawn with replacement, so each holds
about 63 % of the episodes, some of them twice. If RCDTP's fits differ far more than RWDTP's, is the data as
stored a lucky draw, or does resampling itself cost RCDTP its score? `dev/experiments/maze2d_rcdtp_resamples.py`
fitted RCDTP (the test grid's settings and start target) on umaze-v2 as stored, on more bootstrap resamples, on
*subsamples* (63 % of the episodes drawn without replacement, which lose episodes as a bootstrap does but see
none twice) and on new planner *streams* of the same length from other seeds, cut as umaze-v2 is (data that
differ by their seed). All on the validation episodes; the test block was not played.

**Think first:** if the stored fit is simply a lucky one, where should the subsamples' scores fall?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
resamples = pd.read_csv(RESULTS / "maze2d_rcdtp_resamples.csv")
display(resamples[["data", "k", "score", "score_sem", "score_d4rl", "starting_at_goal", "fit_seconds"]])
fig, ax = plt.subplots(figsize=(6, 2.8))
kinds = list(resamples["data"].unique())
for i, kind in enumerate(kinds):
    rows = resamples[resamples["data"] == kind]
    ax.errorbar(rows["score"], np.full(len(rows), i) + np.linspace(-0.15, 0.15, len(rows)), xerr=2 * rows["score_sem"],
                fmt="o", capsize=2)
ax.set(yticks=range(len(kinds)), yticklabels=kinds, xlabel="validation score (our scale); bars: ± 2 standard errors",
       title="RCDTP on umaze-v2: one fit per point");
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
stored = resamples[resamples["data"] == "stored"].iloc[0]
others = resamples[resamples["data"] != "stored"]
summary = others.groupby("data", sort=False)["score"].agg(["mean", "min", "max", "count"])
lines = [f"- stored: **{stored['score']:.1f}** ± {stored['score_sem']:.1f}"]
lines += [f"- {kind} ({int(row['count'])} fits): mean **{row['mean']:.1f}**, from {row['min']:.1f} to {row['max']:.1f}"
          for kind, row in summary.iterrows()]
best_of_all = stored["score"] > others["score"].max()
reading = (f"The stored fit scores above all {len(others)} other fits: it is the best draw here, not a typical one."
           if best_of_all else
           f"The stored fit lies within the other fits' range ({others['score'].min():.1f} to "
           f"{others['score'].max():.1f}).")
spread = others["score"].max() - others["score"].min()
two_se = 2 * others["score_sem"].median()
reading += (f" The other fits spread over {spread:.1f} points, where two standard errors of one fit over its "
            f"episodes are about {two_se:.1f}: " + ("the data, not the evaluation episodes, make most of the spread."
                                                    if spread > 2 * two_se else
                                                    "much of that spread could be evaluation noise."))


def fit_scores(algorithm):
    rows = test[(test["dataset_id"] == "dtp/maze2d/umaze-v2") & (test["algorithm"] == algorithm)]
    return ", ".join(f"{v:.1f}" for v in rows.sort_values("fit")["score"])


test_line = (f"\n\nOn the test block the grid's umaze fits score {fit_scores('rcdtp')} for RCDTP and "
             f"{fit_scores('rwdtp')} for RWDTP (fit 0 first; Section 6's table)."
             if len(test[test["dataset_id"] == "dtp/maze2d/umaze-v2"]) else "")
display(Markdown("\n".join(lines) + f"\n\n{reading}{test_line}\n\nOne fit per point, 20 validation episodes "
                 "each; a fit's standard error is over its episodes. The start target was chosen on fit 0's "
                 "validation score, so the stored fit's number carries that choice too."))
"""),
md(r"""
**Where can RCDTP find what it is asked for?** RCDTP plays $\pi(s, \hat R, t)$ with a high $\hat R$ from wherever
an evaluation episode starts. Below: how far from the goal the data's steps lie, for steps whose return-to-go
reaches a given level, beside how far the evaluation episodes start.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
rtg = returns_to_go(data.rewards, data.episode_starts)
distance = np.linalg.norm(data.observations[:, :2] - goal, axis=1)          # m from the goal cell's centre
levels = [1, 5, 10, 20, 30]
where = pd.DataFrame([{"return-to-go at least": level, "steps": int((rtg >= level).sum()),
                       "median m from goal": np.median(distance[rtg >= level]),
                       "farthest m from goal": distance[rtg >= level].max()} for level in levels]).round(2)
display(where)
eval_env = gym.make(maze2d.ENV_IDS["umaze"])
eval_starts = np.array([np.linalg.norm(eval_env.reset(seed=VALIDATION_SEED + i)[0][:2] - goal) for i in range(20)])
eval_env.close()
near = where[where["farthest m from goal"] < 0.45]
display(Markdown(
    (f"Every step with a return-to-go of {near['return-to-go at least'].min()} or more lies within "
     f"{near['farthest m from goal'].max():.2f} m of the goal, inside the reward circle. "
     if len(near) else "High returns-to-go occur away from the goal too. ")
    + f"The 20 validation episodes start a median {np.median(eval_starts):.2f} m from the goal "
      f"({(eval_starts > 0.45).sum()} of 20 outside the circle). So from such a start, RCDTP asked for a high "
      "return meets a (state, return-to-go) pair the data never hold, and what its trees do there is "
      "extrapolation: a plausible reason, not a proof, why its score moves so much with the draw of the data "
      "while RWDTP's, which only reweights actions the data took in those states, does not."))
"""),
md(r"""
**Testing it: ask only for what the data reach from here.** If extrapolation is the cause, keeping the trees
inside their data should help. `dev/experiments/maze2d_rcdtp_support.py` takes the twelve fits above plus one
more new stream (13 fits) and plays each of them three ways on the validation episodes:

1. *as the grid*: uncapped, as the test grid plays RCDTP. The trees read the running target $g_t$ (the start
   target minus the reward so far) and the timestep $t$. For the twelve fits above this replays the table of
   "One fit or three?": the same scores.
2. *capped at the data*: the trees read
   $$\hat R_t = \min\big(g_t,\ c(x_t)\big),$$
   where $c(x_t)$ is the highest (undiscounted) return-to-go among the 64 dataset steps nearest the current
   position $x_t$. The policy is never asked for more than the data reached from where it is.
3. *return and clock capped*: the return capped as in 2, and the trees also read $\min(t, \tau(x_t))$ in place of
   $t$, where $\tau(x_t)$ is the highest timestep among those neighbours. Cut at the planner's arrivals, most
   episodes are short, so a late step of a 300-step evaluation episode is another input the data rarely hold
   there.

Both caps use the data alone; the fits, the start target and the episodes stay the same.

A second check needs no env: on 4,000 dataset states (each at its own timestep), how much do the fits disagree
on the action (the standard deviation across fits, averaged over the two action entries) when asked for the
start target, against the same states at their own return-to-go?

**Think first:** if extrapolation were the whole story, what should capping do to the mean score, and to the
spread between fits?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
support = maze2d_support_plays("umaze", "validation")   # results/maze2d_rcdtp_support.csv
paired = support.pivot_table(index=["data", "k"], columns="conditioning", values="score", sort=False)
display(paired.round(1))
agreement = pd.read_csv(maze2d_support_path("umaze", agreement=True)).pivot_table(
    index="distance_to_goal", columns="return_to_go_asked", values="action_spread", sort=False)
display(agreement)

as_grid = paired["as the grid"]
lines = [f"- as the grid: mean **{as_grid.mean():.1f}**, from {as_grid.min():.1f} to {as_grid.max():.1f} "
         f"(standard deviation {as_grid.std():.1f})"]
for name in paired.columns.drop("as the grid"):
    gain = paired[name] - as_grid
    gain_se = gain.std(ddof=1) / np.sqrt(len(gain))
    d4rl = support[support["conditioning"] == name]["score_d4rl"].mean()
    lines.append(f"- {name}: mean **{paired[name].mean():.1f}** ({d4rl:.1f} on D4RL's scale), from "
                 f"{paired[name].min():.1f} to {paired[name].max():.1f} (standard deviation {paired[name].std():.1f}); "
                 f"paired gain over the grid's play {gain.mean():+.1f} ± {gain_se:.1f}, higher on {(gain > 0).sum()} "
                 f"of {len(gain)} fits, " + ("beyond" if abs(gain.mean()) > 2 * gain_se else "within")
                 + " two standard errors")
far = agreement.index[-1]
display(Markdown(
    "\n".join(lines)
    + f"\n\nFar from the goal ({far}), the fits disagree on the action by "
      f"{agreement.loc[far, 'start target']:.2f} when asked for the start target and by "
      f"{agreement.loc[far, 'own return-to-go']:.2f} at the states' own return-to-go (actions lie in [-1, 1]). "
      f"One fit per row, {len(paired)} fits, {support['eval_episodes'].iloc[0]} validation episodes each; the "
      "gains' standard error is over the fits."))
capped_both = paired["return and clock capped"]
disagree = agreement["start target"] / agreement["own return-to-go"]
best_as_grid = as_grid.idxmax()
best_name = "the data as stored" if best_as_grid[0] == "stored" else f"{best_as_grid[0]} {best_as_grid[1]}"
ratio = capped_both.std() / as_grid.std()
spread = ("does not shrink" if ratio >= 1 else "barely shrinks" if ratio > 0.75 else "shrinks")
display(Markdown(
    f"**Reading.** Asked for the start target, the fits disagree {disagree.min():.0f} to {disagree.max():.0f} times "
    "more than at the return-to-go the data hold: where the trees extrapolate is where the draws of the data part "
    "ways. Keeping both inputs within the data's reach "
    + ("raises the mean score" if capped_both.mean() > as_grid.mean() else "does not raise the mean score")
    + (", but" if ratio > 0.75 else ", and") + f" the spread between fits {spread} (standard deviation {capped_both.std():.1f} against "
      f"{as_grid.std():.1f}). The fit that scored best as the grid plays it ({best_name}, "
      f"{as_grid.max():.1f}) scores {capped_both.loc[best_as_grid]:.1f} with both caps. "
    + ("So extrapolation explains part of the low score, not why one draw of the data plays so differently from "
       "another. Because $c(x_t)$ is a maximum, the capped target sits at the top edge of what nearby data hold, "
       "where few training steps inform the trees' splits; that may keep the fits apart (the next table tries "
       "lower caps)."
       if ratio > 0.75 else "So extrapolation explains much of both the low score and the spread.")))
"""),
md(r"""
**How high a cap?** $c(x_t)$ and $\tau(x_t)$ above are the *highest* return-to-go and timestep among the 64
nearest dataset steps. The same script (`--neighbours N`, `--quantile Q`) replayed the nine fits of the data as
stored, bootstrapped and subsampled with 16 or 256 neighbours, and with the 0.9- or 0.5-quantile of the 64
neighbours' values in place of the highest: a cap below the edge of the data, where more training steps inform
the trees. Validation episodes, mean over the nine fits, our scale:

**Think first:** a lower cap keeps the trees further inside their data. Should it score better or worse?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
def cap_rule(run):
    q = run["quantile"].iloc[0] if "quantile" in run else 1.0
    return int(run["neighbours"].iloc[0]), "highest" if q == 1 else f"{q:g}-quantile"


cap_variants = ("_k16", "_k256", "_q0.5", "_q0.9")   # other neighbourhoods, then lower quantiles of theirs
runs = [support[support["data"] != "stream"]] + [pd.read_csv(maze2d_support_path("umaze", suffix=variant))
                                                 for variant in cap_variants]
by_rule, both_by_fit = [], {}
for run in runs:
    scores = run.pivot_table(index=["data", "k"], columns="conditioning", values="score", sort=False)
    both_by_fit[cap_rule(run)] = scores["return and clock capped"]
    by_rule.append({"neighbours": cap_rule(run)[0], "cap": cap_rule(run)[1], "fits": len(scores),
                    **scores.mean().to_dict(), "sd over fits, both capped": scores["return and clock capped"].std()})
rules = pd.DataFrame(by_rule).set_index(["neighbours", "cap"]).sort_index()
display(rules.round(1))

default, best = (64, "highest"), rules["return and clock capped"].idxmax()
gap = both_by_fit[best] - both_by_fit[default]
gap_se = gap.std(ddof=1) / np.sqrt(len(gap)) if len(gap) > 1 else float("nan")
lower = [rule for rule in rules.index if rule[1] != "highest"]
display(Markdown(
    f"The best rule on validation, both capped: **{best[1]} of {best[0]} neighbours** "
    f"({rules.loc[best, 'return and clock capped']:.1f})"
    + ("." if best == default else
       f", {gap.mean():+.1f} ± {gap_se:.1f} over the 64-neighbour maximum paired by fit, "
       + ("beyond" if abs(gap.mean()) > 2 * gap_se else "within") + " two standard errors.")
    + " Capping below the edge: "
    + ", ".join(f"the {cap} of {k} neighbours scores {rules.loc[(k, cap), 'return and clock capped']:.1f} "
                f"(sd over fits {rules.loc[(k, cap), 'sd over fits, both capped']:.1f})" for k, cap in lower)
    + f", against {rules.loc[default, 'return and clock capped']:.1f} (sd "
      f"{rules.loc[default, 'sd over fits, both capped']:.1f}) at the highest"
    + ("; the spread between fits narrows as the cap goes down, and the mean falls with it. "
       if all(rules.loc[r, "sd over fits, both capped"] < rules.loc[default, "sd over fits, both capped"] for r in lower)
       else ". ")
    + ("A lower cap asks for less than the nearby data reached, and loses score: the gain comes from asking for "
       "the best the data hold near the ball, not from staying deep inside them."
       if all(rules.loc[r, "return and clock capped"] < rules.loc[default, "return and clock capped"] for r in lower)
       else "A lower cap does not lose score everywhere; read the table.")
    + " The test block below plays the 64-neighbour maximum, fixed before these alternatives were run."))
"""),
md(r"""
The caps were designed on validation episodes; the test block was used only for this final check. The test
grid's own three fits (the data as stored and bootstrap resamples 1 and 2, as in Section 6's table above) played
all three ways on the test block:
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
held_out = maze2d_support_plays("umaze", "test")   # results/maze2d_rcdtp_support_test.csv
display(held_out.pivot_table(index=["data", "k"], columns="conditioning", values="score", sort=False).round(1))
held_out_means = held_out.groupby("conditioning", sort=False)[["score", "score_d4rl"]].mean()
d4rl_grid, d4rl_capped = held_out_means.loc[["as the grid", "return and clock capped"], "score_d4rl"]
paper_umaze = paper.MAZE2D["rcdtp"][maze2d.MAZES.index("umaze")]
display(Markdown(
    f"Mean over the three fits, {held_out['eval_episodes'].iloc[0]} test episodes each: "
    + "; ".join(f"{name} **{row['score']:.1f}** ({row['score_d4rl']:.1f} on D4RL's scale)"
                for name, row in held_out_means.iterrows())
    + f". On D4RL's scale, capping both the return and the timestep moves RCDTP {d4rl_capped - d4rl_grid:+.1f} "
      f"points, to {d4rl_capped:.1f}, still {paper_umaze - d4rl_capped:.1f} below the paper's {paper_umaze:.1f}. "
      "The capped play is a variant of RCDTP, not the paper's method: Section 6's table keeps the grid's RCDTP."))
"""),
md(r"""
**The other mazes.** The same three plays of the test grid's three fits on medium and large, on the validation
block and then the test block, D4RL's scale, mean over the fits:
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
def support_means(maze, block):
    plays = maze2d_support_plays(maze, block)
    if plays is None:
        return None
    means = plays.groupby("conditioning", sort=False)["score_d4rl"].mean()
    return pd.concat([means, pd.Series({"episodes per fit": plays["eval_episodes"].iloc[0]})]).rename((maze, block))


other = [m for m in (support_means(maze, block) for maze in ("medium", "large") for block in ("validation", "test"))
         if m is not None]
if other:
    other_table = pd.DataFrame(other).round(1)
    other_table.index.names = ["maze", "block"]
    other_table["paper's RCDTP"] = [round(paper.MAZE2D["rcdtp"][maze2d.MAZES.index(maze)], 1)
                                      for maze, _ in other_table.index]
    display(other_table)
    test_rows = other_table.xs("test", level="block")
    moved = test_rows["return and clock capped"] - test_rows["as the grid"]
    display(Markdown("On the test block, capping both the return and the timestep moves RCDTP "
                     + ", ".join(f"{moved[m]:+.1f} points on {m} (to {test_rows.loc[m, 'return and clock capped']:.1f})"
                                 for m in moved.index)
                     + ". Three fits per maze, so read the direction, not the decimals."))
else:
    print("the plays on medium and large are not in results/ yet")
"""),
md(r"""
**Against the baselines.** Section 6 asks whether RCDTP beats the Decision Transformer and %BC on the top 10 %
on every maze. Below, per maze, the grid's RCDTP and the capped play of the same three fits on the same test
block, each set against those cells of Section 6's table (D4RL's scale, the same two-standard-error test):
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
def capped_cell(maze):
    # the test grid's three RCDTP fits played with both caps, as one cell: mean and sd over the fits, D4RL's scale
    plays = maze2d_support_plays(maze, "test")
    if plays is None:
        return None
    scores = plays[plays["conditioning"] == "return and clock capped"]["score_d4rl"]
    return pd.Series({"score": scores.mean(), "score_std_over_fits": scores.std(), "fits": len(scores)})


def on_d4rl(row):
    return pd.Series({"score": row["score_d4rl"], "score_std_over_fits": row["score_d4rl_std_over_fits"],
                      "fits": row["fits"]})


by_method = table.set_index(["maze", "method"])
lines, running = [], unfinished("maze2d-test", test)       # cells with fewer fits than planned
grid_label = {"dt": "dt", "bc-10": "bc (top 0.1)"}            # how the grid names the two cells
for maze in maze2d.MAZES:
    capped = capped_cell(maze)
    if capped is None:
        continue
    parts = []
    for rival in ("dt", "bc-10"):
        if (maze, rival) not in by_method.index or (f"dtp/maze2d/{maze}-v2", grid_label[rival]) in running:
            parts.append(f"{rival}: its fits have not all run yet")
            continue
        other = on_d4rl(by_method.loc[(maze, rival)])
        grid_above = (maze, "rcdtp") in by_method.index and beyond_noise(on_d4rl(by_method.loc[(maze, "rcdtp")]), other)
        parts.append(f"{rival} {other['score']:.1f}: as the grid {'above' if grid_above else 'not above'}, capped "
                     f"{'above' if beyond_noise(capped, other) else 'not above'} beyond the noise")
    grid_rc = by_method.loc[(maze, "rcdtp"), "score_d4rl"] if (maze, "rcdtp") in by_method.index else float("nan")
    lines.append(f"- **{maze}**: RCDTP as the grid {grid_rc:.1f}, capped **{capped['score']:.1f}** "
                 f"(sd over fits {capped['score_std_over_fits']:.1f}); " + "; ".join(parts))
display(Markdown("\n".join(lines) + "\n\nThe capped play is a variant, measured once on the test block after "
                 "the caps were designed on validation: it shows how much of RCDTP's gap to the baselines "
                 "extrapolation accounts for, not a score of the paper's method."))
"""),
md(r"""
## Takeaways
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
def count(tree, rival):
    both, wins = verdicts.get((tree, rival), ([], []))
    return f"{len(wins)} of {len(both)} mazes" if both else "no maze yet (cells still to run)"


by_cut = best_cut.set_index(["maze", "cut", "policy"])["score"]
fixed_cut, arrival_cut = best_cut["cut"].unique()[:2]
cut_mazes = list(best_cut["maze"].unique())
display(Markdown("\n".join([
    "- With a sparse reward, RWDTP's weights follow the goal steps ahead *within an episode*; cut at the planner's "
    "arrivals, the heaviest fall on episodes that start at the goal (Section 3), so the power $p$ decides how much "
    "of the rest keeps any weight (Section 5).",
    f"- Return weighting beat cloning the data with trees (DTP-BC) beyond the noise on {count('rwdtp', 'dtp-bc')}, "
    f"and %BC on the top 10 % on {count('rwdtp', 'bc-10')} (Section 6).",
    "- A return-conditioned tree saturates in its return-to-go: at one state and time, targets at or above the highest "
    "split act the same (Section 4, Exercise 2). "
    + ("A larger start target still earned more, beyond the noise, as the countdown predicts: it stays above the "
       "split for more rewards." if larger_earned else "The larger start targets did not earn more beyond the noise."),
    "- How a stream is cut into episodes decides what a return-to-go means. RCDTP's best validation score among Section 4's "
    "candidates (`q100+800` included) is "
    + ", ".join(f"{by_cut[(m, fixed_cut, 'rcdtp')]:.1f} cut at fixed length and "
                f"{by_cut[(m, arrival_cut, 'rcdtp')]:.1f} cut at the planner's arrivals on {m}" for m in cut_mazes)
    + " (Section 4 says which differences are beyond the noise).",
    f"- RCDTP's umaze score depends on the data it is fitted on: {len(others)} fits on resampled or regenerated "
    f"episodes scored from {others['score'].min():.1f} to {others['score'].max():.1f} on the validation episodes, "
    f"the data as stored {stored['score']:.1f} (Section 6, \"One fit or three?\"). Quote the mean over fits.",
    f"- Asked for a return the data never reach where it is (and often a late timestep), RCDTP extrapolates, and "
    f"its fits disagree most on the action for such returns; on umaze, capping both at the data's reach raised its "
    f"mean (our scale) from "
    f"{as_grid.mean():.1f} to "
    f"{capped_both.mean():.1f} over {len(paired)} validation fits, and from "
    f"{held_out_means.loc['as the grid', 'score']:.1f} to {held_out_means.loc['return and clock capped', 'score']:.1f} "
    "over the test grid's three (Section 6, \"Testing it\", gives all three mazes on D4RL's scale).",
    "- Compare at honest budgets: the plot of Section 6 puts every method at its own training time, on one axis.",
])))
"""),
md(r"""

## Exercises

### Exercise 1 · The discounted return by hand

Compute the discounted return $R_n$ ($\gamma = 0.99$) of the best episode (the steps `best_steps`) by a backward
loop,
$R_n = r_n + \gamma R_{n+1}$, and check it against `discounted_returns`.
"""),
code(r"""
best = int(np.argmax(returns))                             # the episode with the most goal steps
best_steps = slice(first_step[best], last_step[best] + 1)


def check_returns(best_episode_returns):
    assert best_episode_returns is not None, "return the array for the best episode"
    expected = discounted_returns(data.rewards, data.episode_starts, gamma=0.99)[best_steps]
    assert np.allclose(best_episode_returns, expected), "R_n = r_n + 0.99 R_(n+1), from the episode's end"
    print(f"correct: R_0 = {best_episode_returns[0]:.3f} over the best episode's {len(expected)} steps")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
def discounted(rewards, gamma):
    raise NotImplementedError("Exercise 1: a backward loop over one episode's rewards")

check_returns(discounted(data.rewards[best_steps], 0.99))
"""),
code(r"""
# Worked solution
def discounted(rewards, gamma):
    out, running = np.zeros(len(rewards)), 0.0
    for n in range(len(rewards) - 1, -1, -1):
        running = rewards[n] + gamma * running
        out[n] = running
    return out

check_returns(discounted(data.rewards[best_steps], 0.99))
""", hidden=True),
md(r"""
### Exercise 2 · Two targets that act the same

Write `first_action(policy, target, observation)`: reset the policy with the start target, then act once. The
check tries 2× and 5× `highest_split` (both above every split on the return-to-go: the same action expected) from
a start at the goal, and shows what a target of 0 (below every split) does there.
"""),
code(r"""
def reference_action(target, observation):
    # RCDTP asked for `target` at the first step of an episode that starts at `observation`
    rcdtp.reset(np.array([target]))
    return rcdtp.act(observation[None])[0]


def check_same(first_action):
    assert first_action is not None, "write first_action(policy, target, observation)"
    # a start inside the goal circle, where the data's highest-return episodes begin
    observation = np.array([*maze2d.cell_centre("umaze", maze2d.GOAL_CELLS["umaze"]), 0.0, 0.0], dtype=np.float32)
    answers = {f: first_action(rcdtp, f * highest_split, observation) for f in (2, 5)}
    for f, action in answers.items():
        assert np.allclose(action, reference_action(f * highest_split, observation)), \
            f"reset the policy with the target ({f} x highest_split), then act once on the observation"
    assert np.allclose(answers[2], answers[5]), "above the highest split the trees take the same branches"
    low = first_action(rcdtp, 0.0, observation)
    assert np.allclose(low, reference_action(0.0, observation)), "the same for a target of 0"
    print(f"correct: the same action for both high targets, {np.round(answers[2], 3)}. The target 0 gives "
          f"{np.round(low, 3)}: " + ("other branches, another action." if not np.allclose(answers[2], low) else
                                     "the same; from this state the trees' paths never test the return-to-go."))
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
def first_action(policy, target, observation):
    raise NotImplementedError("Exercise 2: reset the policy with the target, act on the observation")

check_same(first_action)
"""),
code(r"""
# Worked solution
def first_action(policy, target, observation):
    policy.reset(np.array([target]))
    return policy.act(observation[None])[0]

check_same(first_action)
""", hidden=True),
md(r"""
## Questions
1. Does plain behaviour cloning (`bc-100` in Section 6) reach the goal? Why might it not, when the planner reaches
   every target?
2. How does filtered BC (top 10 %) compare across the three mazes in Section 6's table, and why?
3. Why does a return-conditioned tree act the same for every target above its highest split, and why can a
   larger start target still earn more (Section 4)? What would a network do there?
4. How would you change the data so that RCDTP's best episodes stay at the goal?

**Next:** [06 · Racecar](06_racecar.ipynb).
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
print(f"this run took {(time.perf_counter() - lesson_start) / 60:.1f} min")
"""),
]
write(sys.argv[1] if len(sys.argv) > 1 else str(Path(__file__).resolve().parents[2] / "notebooks") + "/" + "05_maze2d.ipynb", cells)
