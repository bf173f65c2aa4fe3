import sys; from pathlib import Path; sys.path.insert(0, str(Path(__file__).resolve().parent))
from nbbuild import md, code, write

cells = [
md(r"""
# 12 · Return conditioning: ask RCDTP for a return, see what it delivers

**You need:** [01 · CartPole and Pendulum](01_cartpole_pendulum.ipynb) (RCDTP rebuilt from a plain
`XGBRegressor`) and [02 · MuJoCo locomotion](02_mujoco_locomotion.ipynb). **Run time:** about 1½ minutes in full
mode on a 2-core CPU with the datasets on disk (two RCDTP fits and about 70 live episodes; the grid of
Section 4 is read from `results/return_conditioning.csv`); quick mode about a minute. The last cell prints this
run's. **Next:** [13 · A critic's help](13_iql_guided.ipynb). Terms: [glossary](glossary.md). Scores and their ±:
[how to read our numbers](reading_our_numbers.md).

**What you will learn**
- what "conditioning on a target return" means at run time: the target counts down by each reward;
- how the return RCDTP achieves follows the target you give it on data with a wide spread of returns, and where
  it stops following;
- how a Decision Transformer, trained on the same data until its validation score stopped improving or 20
  minutes ran out, follows the same targets;
- why the timestep is a real input of the policy, not bookkeeping.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
import time

from dtp_course.config import quick_mode

lesson_start = time.perf_counter()
print("mode:", "quick (DTP_QUICK=1: small datasets, 1 episode per target)" if quick_mode() else "full")
"""),
md(r"""
## Setup

The data are the SAC-made medium-replay sets (`v1`, `data/cards/locomotion.md`): every transition the SAC run
stored in its replay buffer up to the medium checkpoint, so the episodes range from a near-random policy to the
medium one. That spread is what return conditioning needs: the trees see many return-to-go values for similar
states.
"""),
code(r"""
import gymnasium as gym
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from IPython.display import Markdown, display

from dtp_course import RCDTP, evaluate, load_dataset, plots
from dtp_course.config import REPO_ROOT, pick
from dtp_course.experiments import grids, paper
from dtp_course.experiments.grid import BLOCKS, committed_results, row_key, start_target
from dtp_course.experiments.settings import LOCOMOTION

SETTINGS = LOCOMOTION.tree("rcdtp")
print("RCDTP:", SETTINGS)
TEST_SEED = BLOCKS["test"][0]          # first env seed of the test block
datasets = {robot: load_dataset(f"dtp/{robot}/medium-replay-v1") for robot in ("hopper", "walker2d")}
pd.DataFrame([{"data": d.dataset_id, "steps": len(d), "episodes": d.n_episodes,
               "mean return": d.episode_returns().mean(), "best return": d.episode_returns().max()}
              for d in datasets.values()]).round(0)
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
fig, axes = plt.subplots(1, 2, figsize=(12, 3))
for ax, (robot, data) in zip(axes, datasets.items()):
    plots.episode_returns(data, ax=ax, title=f"{robot} medium-replay-v1: the returns RCDTP can learn to ask for")
fig.tight_layout()
"""),
md(r"""
## 1 · The idea

RCDTP fits one regression from the state, the return still to come and the timestep to the action the data took:

$$\pi_{\text{RC}}(s_t, \hat R_t, t) \approx a_t, \qquad \hat R_t = \sum_{t' \ge t} r_{t'} \ \text{(in the data)}.$$

At run time nobody knows the return still to come, so we *ask* for one. The episode starts with a target $G$ and
the target counts down by each reward received:

$$\hat R_0 = G, \qquad \hat R_{t+1} = \hat R_t - r_t .$$

If the trees learned which actions went with which remaining return, asking for more should get more, up to what
the data show. Lesson 01 rebuilt this fit with a plain `XGBRegressor` on $(s, \hat R, t)$; here we use `RCDTP`
with the course's settings (printed above).

**Think first:** the best episode in each set is far above the mean. Will RCDTP reach it when asked?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
rcdtp = {robot: RCDTP(**SETTINGS, seed=0, verbose=False).fit(data) for robot, data in datasets.items()}
for robot, policy in rcdtp.items():
    print(f"{robot}: fit {policy.fit_time_:.0f} s, best return in the data {policy.max_return_:.0f}")
"""),
md(r"""
## 2 · One episode by hand: the target counts down

This is all return conditioning is at run time. `reset(target_return)` sets $\hat R_0$; each step the policy sees
$\hat R_t$ and $t$ as features, and `observe(reward)` takes the reward off.
"""),
code(r"""
def run_episode(policy, env_id, target, seed=TEST_SEED):
    # One episode; a DataFrame of the step, the target still wanted and the return so far.
    env = gym.make(env_id)
    observation, _ = env.reset(seed=seed)
    policy.reset(target_return=target)
    rows, total, done = [], 0.0, False
    while not done:
        rows.append({"step": int(policy.timestep[0]), "target still wanted": float(policy.target_return[0]),
                     "return so far": total})
        observation, reward, terminated, truncated, _ = env.step(policy.act(observation))
        policy.observe(reward)                        # R_{t+1} = R_t - r_t ;  t += 1
        total += reward
        done = terminated or truncated
    rows.append({"step": int(policy.timestep[0]), "target still wanted": float(policy.target_return[0]),
                 "return so far": total})
    env.close()
    return pd.DataFrame(rows)
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
hopper_best = rcdtp["hopper"].max_return_
slider_targets = [round(f * hopper_best, -1) for f in (0.25, 0.5, 0.75, 1.0)]

def draw_episode(target):
    trace = run_episode(rcdtp["hopper"], datasets["hopper"].env_id, target)
    ax = trace.plot(x="step", y=["target still wanted", "return so far"], figsize=(7, 3))
    ax.axhline(target, color="gray", linestyle=":", linewidth=1)
    ax.set(xlabel="step", ylabel="return", title=f"hopper RCDTP asked for {target:.0f}: "
           f"it got {trace['return so far'].iloc[-1]:.0f} in {len(trace) - 1} steps")

slider = plots.with_slider(draw_episode, options=slider_targets, value=slider_targets[1], description="target")
"""),
md(r"""
## 3 · Achieved against target, live

Start targets from 10 % to 125 % of the best return in the data (the rules `x0.1` ... `x1.25` of
`grids.RETURN_SWEEP`, computed from the data alone), a few test episodes each, on this one fit. A perfect
return-conditioned policy would sit on the diagonal up to the best return it has seen, and flatten beyond.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
def sweep(policy, data, rules, episodes, name):
    rows = []
    for rule in rules:
        target = start_target(data, rule)
        result = evaluate(policy, data, episodes=episodes, seed=TEST_SEED, target_return=target, progress=False)
        rows += [{"target": target, "achieved": r, "policy": name} for r in result.returns]
    return pd.DataFrame(rows)

live = {robot: sweep(rcdtp[robot], data, grids.RETURN_SWEEP, pick(5, 1), "RCDTP, one fit (live)")
        for robot, data in datasets.items()}
fig, axes = plt.subplots(1, 2, figsize=(14, 4.6))
for ax, (robot, table) in zip(axes, live.items()):
    plots.target_vs_achieved(table, ax=ax, title=f"{robot}: achieved against asked (live, {pick(5, 1)} episodes per target)")
    ax.axvline(rcdtp[robot].max_return_, color="gray", linestyle=":", label="best return in the data")
    plots.return_scales(ax, datasets[robot].dataset_id, datasets[robot].ref_min_score, datasets[robot].ref_max_score)
    ax.legend(fontsize=8)
fig.tight_layout()
"""),
md(r"""
## 4 · Under the protocol, beside a Decision Transformer

A few live episodes from one fit cannot tell a trend from noise. `dtp-course reproduce return-conditioning
--seeds 0 1 2` fitted RCDTP on three datasets (fit 0: the set as stored; fits 1-2: bootstrap resamples of its
episodes) and drove each fit for 50 test episodes at each of the six targets, on both robots (a target rule such as `x0.5` reads each fit's own data, so the asks differ a little between
fits; the table gives their mean). On hopper it also
trained d3rlpy's Decision Transformer on the same three datasets, with the course's baseline budget: trained until its
score on the validation block stopped improving, or 20 minutes, whichever came first; it was then asked for four
of the targets. The table gives the achieved return's mean over fits and its spread over fits (sd), and the
mean normalized score on both scales (`score`: our random and expert references; `score_d4rl`: D4RL's). The
`x1` row asks for the data's best return, the rule `q100` of [lesson 02](02_mujoco_locomotion.ipynb)'s
validation; the line above the table says where that row repeats a Table 1 cell.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
path = REPO_ROOT / "results" / "return_conditioning.csv"
grid = pd.read_csv(path) if path.exists() else pd.DataFrame(columns=["key", "return_mean", "score", "score_d4rl", "episodes"])
expected = pd.DataFrame([{**cell, "key": row_key(cell)} for cell in grids.return_conditioning_cells((0, 1, 2))])
cells_done = expected.merge(grid[["key", "return_mean", "score", "score_d4rl", "episodes", "start_target"]], on="key", how="left")
missing = cells_done[cells_done["return_mean"].isna()]
if len(missing):   # only when the CSV lacks cells of the grid (a grid of your own, run part-way)
    print(f"{len(expected) - len(missing)} of {len(expected)} cells run; missing: "
          + ", ".join(sorted({f"{r.dataset_id} {r.algorithm}" for r in missing.itertuples()})))


# The full sets' best returns (results/locomotion_datasets.csv). Each row records the target it asked for
# (start_target): F times the best return of *its* data, so a bootstrap fit whose resample missed the best
# episode asked for a little less. The table gives the mean ask over the fits.
full_best = pd.read_csv(REPO_ROOT / "results" / "locomotion_datasets.csv").set_index("dataset_id")["return_max"]


def follow_table(rows):
    rows = rows.dropna(subset=["return_mean"]).copy()
    rows["robot"] = rows["dataset_id"].str.split("/").str[1]
    return (rows.groupby(["robot", "algorithm", "target"])
                .agg(asked=("start_target", "mean"), achieved=("return_mean", "mean"),
                     sd_over_fits=("return_mean", "std"), score=("score", "mean"), score_d4rl=("score_d4rl", "mean"),
                     fits=("fit", "nunique"), episodes_per_fit=("episodes", "mean"))
                .reset_index().sort_values(["robot", "algorithm", "asked"]))

follow = follow_table(cells_done)
with committed_results():   # what Table 1 plays on these sets (both validation stages, lesson 02)
    chosen = grids.table1_chosen()
repeats = {robot: chosen[(f"dtp/{robot}/medium-replay-v1", "rcdtp")] for robot in datasets}
display(Markdown("Table 1's RCDTP on these sets: " + "; ".join(
    f"{robot} `{o['target']}`" + (" with the paper's K and D, so its `x1` row is that cell again"
                                  if o["target"] == "q100" and "n_estimators" not in o else "")
    for robot, o in repeats.items()) + "."))
follow.round({"asked": 0, "achieved": 0, "sd_over_fits": 0, "score": 1, "score_d4rl": 1})
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
fig, axes = plt.subplots(1, 2, figsize=(14, 4.6))
for ax, robot in zip(axes, datasets):
    for algorithm, colour in (("rcdtp", "tab:blue"), ("dt", "tab:orange")):
        part = follow[(follow["robot"] == robot) & (follow["algorithm"] == algorithm)]
        if len(part):
            ax.errorbar(part["asked"], part["achieved"], yerr=part["sd_over_fits"], marker="o", capsize=3,
                        color=colour, label=f"{algorithm.upper()}, mean of {int(part['fits'].max())} fits "
                                            "(bars: sd over fits)")
    top = full_best[f"dtp/{robot}/medium-replay-v1"]
    ax.plot([0, 1.3 * top], [0, 1.3 * top], "k--", linewidth=1, label="achieved = asked")
    ax.axvline(top, color="gray", linestyle=":", label="best return in the data")
    ax.set(xlabel="target asked (start return)", ylabel="achieved return (test block)",
           title=f"{robot} medium-replay-v1")
    plots.return_scales(ax, datasets[robot].dataset_id, datasets[robot].ref_min_score, datasets[robot].ref_max_score)
    ax.legend(fontsize=8)
fig.tight_layout()
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
def stops_following(part, tolerance=0.8):
    # The largest target the policy still reaches to within `tolerance` of what was asked.
    kept = part[part["achieved"] >= tolerance * part["asked"]]
    return float(kept["asked"].max()) if len(kept) else float("nan")

lines, moved_by = [], {}
for (robot, algorithm), part in follow.groupby(["robot", "algorithm"]):
    best = full_best[f"dtp/{robot}/medium-replay-v1"]
    reach = stops_following(part)
    inside = part[part["asked"] <= best]          # asks the data can back
    moved = inside["achieved"].max() - inside["achieved"].min()
    moved_by[(robot, algorithm)] = moved
    lines.append(f"- {robot}, {algorithm.upper()}: from an ask of {inside['asked'].min():.0f} to "
                 f"{inside['asked'].max():.0f} its mean return moves by **{moved:.0f}** "
                 f"({inside['achieved'].min():.0f} to {inside['achieved'].max():.0f}); it reaches 80 % of the ask "
                 f"up to **{reach:.0f}** ({reach / best:.0%} of the data's best, {best:.0f}); its highest mean "
                 f"return is **{part['achieved'].max():.0f}** (a normalized score of "
                 f"**{part['score'].max():.1f}** on our scale, **{part['score_d4rl'].max():.1f}** on D4RL's).")
dt_rows = grid[grid["key"].isin(expected.loc[expected["algorithm"] == "dt", "key"])]
if len(dt_rows):
    lines.append(f"- The Decision Transformer trained for {dt_rows['gradient_steps'].min():.0f}-"
                 f"{dt_rows['gradient_steps'].max():.0f} gradient steps ({dt_rows['fit_seconds'].min():.0f}-"
                 f"{dt_rows['fit_seconds'].max():.0f} s per fit; stopped by: "
                 f"{', '.join(sorted(set(dt_rows['stopped'].astype(str))))}).")
display(Markdown("\n".join(lines) if lines else "`results/return_conditioning.csv` has no rows: run the command above."))
"""),
md(r"""
## 5 · The timestep is an input

RCDTP also sees $t$. In medium-replay data, late timesteps come only from episodes that did not fall early, which
are the better ones. So what does the policy do when it is told the episode is already old?

**Think first:** start an episode with the timestep feature at 500 instead of 0 and the same target. Will the
return go up, down, or stay?
"""),
code(r"""
def late_start(policy, env_id, target, start_step, seed=TEST_SEED):
    # Achieved return when the policy believes the episode is already start_step steps old.
    env = gym.make(env_id)
    observation, _ = env.reset(seed=seed)
    policy.reset(target_return=target)
    policy.timestep[:] = start_step
    total, done = 0.0, False
    while not done:
        observation, reward, terminated, truncated, _ = env.step(policy.act(observation))
        policy.observe(reward)
        total += reward
        done = terminated or truncated
    env.close()
    return total

late = {start: late_start(rcdtp["hopper"], datasets["hopper"].env_id, hopper_best, start) for start in (0, 500)}
change = late[500] / late[0] - 1 if late[0] else float("nan")
verdict = "barely changed on this episode" if abs(change) < 0.2 else \
    ("fell" if change < 0 else "rose") + f" by {abs(change):.0%}"
at_best = follow[(follow["robot"] == "hopper") & (follow["algorithm"] == "rcdtp") & (follow["target"] == "x1")]
mean_text = (f" For scale: Section 4's `x1` row (the data's best, asked {at_best['asked'].iloc[0]:.0f} on average over "
             f"its {int(at_best['fits'].iloc[0])} fits, since a bootstrap resample may miss the best episode) "
             f"achieved {at_best['achieved'].iloc[0]:.0f} over 50 episodes per fit, so one episode can land far from "
             "the mean." if len(at_best) else "")
display(Markdown(f"Asked for the data's best ({hopper_best:.0f}): **{late[0]:.0f}** with the timestep starting at "
                 f"0, **{late[500]:.0f}** starting at 500 (one test episode each). The return {verdict}."
                 + mean_text))
"""),
md(r"""
States at step 500 paired with a start-of-episode posture and a large return still wanted are rare or absent in
the data, so what the trees do there is an extrapolation, and one episode cannot say how it goes in general
(question 2 asks you to look further). The timestep is an input of the policy like any
other; only its splits decide how much it matters.

## Takeaways
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
dt_line = ""
hopper = follow[follow["robot"] == "hopper"]
common = sorted(set(hopper.loc[hopper["algorithm"] == "dt", "target"]) & set(hopper.loc[hopper["algorithm"] == "rcdtp", "target"]))
if common:
    span = {a: hopper[(hopper["algorithm"] == a) & hopper["target"].isin(common)]["achieved"] for a in ("dt", "rcdtp")}
    moved_dt, moved_rc = (span[a].max() - span[a].min() for a in ("dt", "rcdtp"))
    dt_line = (f"\n- On hopper, over the asks both were given ({', '.join(t.lstrip('x') for t in common)} times the data's best), the Decision "
               f"Transformer's mean return moved by **{moved_dt:.0f}**, RCDTP's by **{moved_rc:.0f}** (Section 4): "
               + ("here the trees follow a target far more than the network does." if moved_rc > 2 * moved_dt else
                  "the network follows a target about as much as the trees, or more." if moved_dt >= moved_rc else
                  "the trees follow a target more than the network does.")
               + f" The network trained for at most {dt_rows['gradient_steps'].max():,.0f} gradient steps on a CPU "
               f"budget, against the {paper.DT_GRADIENT_STEPS:,} of the Decision Transformer's own Gym-MuJoCo runs: "
               "read the gap as the trees against a lightly trained network.")
rc = follow[follow["algorithm"] == "rcdtp"]
shortfall = {r: part.set_index("target").eval("asked - achieved") for r, part in rc.groupby("robot")}
beyond = {r: part.loc[part["target"] == "x1.25", "achieved"].iloc[0] - part.loc[part["target"] == "x1", "achieved"].iloc[0]
          for r, part in rc.groupby("robot") if {"x1", "x1.25"} <= set(part["target"])}
display(Markdown(
    "- Return conditioning is one extra feature and one subtraction per step; the trees learn which actions went "
    "with which remaining return in the data.\n"
    "- The shortfall (ask minus achieved return) grows from an ask of half the data's best to the best itself: "
    + ", ".join(f"{r} **{v['x0.5']:.0f}** → **{v['x1']:.0f}**" for r, v in shortfall.items()
                if {"x0.5", "x1"} <= set(v.index))
    + "; asking for 1.25 times the data's best instead of the best itself changes the achieved return by "
    + ", ".join(f"**{v:+.0f}** ({r})" for r, v in beyond.items()) + " (Section 4's table; its sentences give, per "
    "robot, up to which ask 80 % of it is reached). Few episodes that good exist to learn from, and a tree cannot "
    "extrapolate beyond the return-to-go values it split on: asking for more than the data support is not a free "
    "improvement." + dt_line + "\n"
    "- One target does not pin down one behaviour: look at the spread of the live episodes at each target in "
    "Section 3, and at the bars (sd over fits) in Section 4.\n"
    "- Read Section 4, not Section 3, for the trend: three fits and 50 episodes per target, with the spread over "
    "fits."))
"""),
md(r"""

## Exercises

### Exercise 1 · A start target from the data alone

The protocol grids choose RCDTP's start target on validation episodes from rules that read only the data's
episode returns. Compute the `q90` rule for hopper's medium-replay data by hand: the 90 % quantile of its episode
returns.
"""),
code(r"""
def check_q90(value):
    assert value is not None, "set your_q90 first"
    expected = start_target(datasets["hopper"], "q90")
    assert np.isclose(value, expected), "np.quantile of the episode returns at 0.9"
    print(f"correct: {value:.0f}, against a best of {datasets['hopper'].episode_returns().max():.0f}")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
your_q90 = None  # your code
check_q90(your_q90)
"""),
code(r"""
# Worked solution
check_q90(float(np.quantile(datasets["hopper"].episode_returns(), 0.9)))
""", hidden=True),
md(r"""
### Exercise 2 · Where does it stop following?

From Section 4's table `follow`, find for walker2d's RCDTP the largest target it reaches to within 90 % (achieved
$\ge 0.9\times$ asked; a return above the ask counts as reaching it). Return the target (the `asked` column), or `nan` if none is reached.
"""),
code(r"""
def check_reach(value):
    part = follow[(follow["robot"] == "walker2d") & (follow["algorithm"] == "rcdtp")]
    expected = stops_following(part, 0.9)
    assert value is not None, "set your_reach first"
    assert (np.isnan(value) and np.isnan(expected)) or np.isclose(value, expected), \
        "the largest asked value with achieved >= 0.9 * asked"
    print(f"correct: {value:.0f}")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
your_reach = None  # your code
check_reach(your_reach)
"""),
code(r"""
# Worked solution
walker = follow[(follow["robot"] == "walker2d") & (follow["algorithm"] == "rcdtp")]
reached = walker[walker["achieved"] >= 0.9 * walker["asked"]]
check_reach(float(reached["asked"].max()) if len(reached) else float("nan"))
""", hidden=True),
md(r"""
### Exercise 3 · The countdown

Run `run_episode` on walker2d's RCDTP asked for half the data's best, and return the last "target still wanted".
It should equal the ask minus the episode's return.
"""),
code(r"""
def check_countdown(trace):
    assert trace is not None, "return run_episode's DataFrame"
    asked = 0.5 * rcdtp["walker2d"].max_return_
    left, got = trace["target still wanted"].iloc[-1], trace["return so far"].iloc[-1]
    assert np.isclose(trace["target still wanted"].iloc[0], asked), "start at half the best return"
    assert np.isclose(left, asked - got, atol=1e-3), "the target counts down by each reward"
    print(f"correct: asked {asked:.0f}, got {got:.0f}, {left:.0f} left")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
your_trace = None  # your code
check_countdown(your_trace)
"""),
code(r"""
# Worked solution
check_countdown(run_episode(rcdtp["walker2d"], datasets["walker2d"].env_id, 0.5 * rcdtp["walker2d"].max_return_))
""", hidden=True),
md(r"""
## Questions
1. Why does the achieved return follow the target only up to a point, and why is that point below the data's best
   episode?
2. What happens when the timestep input is set to a value the data show mostly for good episodes?
3. How would you choose a start target using the data alone, and on which episodes would you check the choice?
4. Why does Section 4 need several fits, not only more episodes?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
print(f"this run: {(time.perf_counter() - lesson_start) / 60:.1f} minutes")
"""),
md(r"""
**Next:** [13 · A critic's help](13_iql_guided.ipynb).
"""),
]
write(sys.argv[1] if len(sys.argv) > 1 else str(Path(__file__).resolve().parents[2] / "notebooks") + "/" + "12_return_conditioning.ipynb", cells)
