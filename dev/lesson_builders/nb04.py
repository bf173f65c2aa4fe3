import sys; from pathlib import Path; sys.path.insert(0, str(Path(__file__).resolve().parent))
from nbbuild import md, code, write

cells = [
md(r"""
# 04 · Franka Kitchen: scripted subtask controllers, D4RL-style datasets, trees that chain tasks

**You need:** [02 · MuJoCo locomotion](02_mujoco_locomotion.ipynb). **Run time:** about 2 minutes in full mode on
a 2-core CPU with the datasets on disk; making them first takes about 45 minutes once (the data card gives each set's time)
(`dtp-course datasets make dtp/kitchen/complete-v1`, `complete-v0`, `partial-v0`, `mixed-400-v1`); quick mode
under 2. The last cell
prints this run's. **Next:** [05 · Maze2d](05_maze2d.ipynb). Terms: [glossary](glossary.md). Scores and their ±:
[how to read our numbers](reading_our_numbers.md).

**What you will learn**
- how Franka Kitchen's arm is driven: the action names a joint *velocity*, but the env turns it into a target for
  a *position servo*, so the arm sags under gravity unless the controller adds $g(q) / k_p$;
- how a scripted controller reaches a handle: damped least-squares inverse kinematics on MuJoCo's Jacobian, and
  small phase machines (approach, grip, drive the part along its own joint, let go);
- how D4RL's three kitchen datasets are defined (*complete*, *partial*, *mixed*, each with its target set) and
  how we rebuild them with scripted demonstrators and DART perturbations;
- why the trees score far lower on *mixed* data whose subtask order is random than on data that keep an order;
- what a sparse task reward does to RWDTP's weights and RCDTP's return-to-go, and why a dataset whose episodes
  stop on their last task gives that task weight 0;
- how the trees score under the held-out protocol next to the paper's (D4RL human data), and what two changes
  to the data (a tail after the last task, four times the demonstrations) did to the score.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
import time

from dtp_course.config import quick_mode

lesson_start = time.perf_counter()
print("mode:", "quick (DTP_QUICK=1: 2-4 episodes per dataset, 20 trees, 1 evaluation episode)" if quick_mode()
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

from dtp_course import RCDTP, RWDTP, evaluate, load_dataset
from dtp_course.config import REPO_ROOT, pick
from dtp_course.demonstrators import kitchen
from dtp_course.experiments import grids, paper
from dtp_course.experiments.grid import BLOCKS, start_target
from dtp_course.experiments.tables import beyond_noise, summarize_fits
from dtp_course.policies import rwdtp_weights
from dtp_course.returns import return_weights, returns_to_go

KINDS = ["complete", "partial", "mixed"]
DATA_IDS = grids.KITCHEN_COURSE_IDS   # complete-v1, partial-v0, mixed-400-v1; Section 5 also tests complete-v0, mixed-v1
KIND_OF = {"complete-v0": "complete", "complete-v1": "complete", "partial-v0": "partial", "mixed-v1": "mixed",
           "mixed-400-v1": "mixed"}
RESULTS = REPO_ROOT / "results"
TEST_SEED, TEST_EPISODES = BLOCKS["test"][0], pick(10, 1)   # live; the grid uses 50 per fit
"""),
md(r"""
## Section 1 · Velocity actions on position servos, and gravity

`FrankaKitchen-v1` (gymnasium-robotics 1.4.2) clips the action $a$ to $[-1, 1]$, scales it to 2 rad/s and sets
every actuator's target to

$$q^\text{target} = q^\text{observed} + 2\,a\,\Delta t, \qquad \Delta t = 0.08\ \text{s}.$$

The actuators are position servos, $\tau = k_p\,(q^\text{target} - q)$, with $k_p = 870$ on joints 1-4 and 120
on 5-7. A zero action therefore does not hold the arm: the servo only pushes once the arm has sagged by
$g(q) / k_p$, and the next target starts from the sagged angle, so the arm keeps sinking.
`KitchenKinematics.to_action` adds the gravity torques $g(q)$ (`mujoco.mj_rne` at zero velocity, on a private
copy of the model) as feed-forward.

**Think first:** which joints will sink most without it?
"""),
code(r"""
kin = kitchen.KitchenKinematics()
for compensate in (False, True):
    env = gym.make(kitchen.ENV_ID)
    observation, _ = env.reset(seed=0)
    start_observation, start = observation.copy(), observation[:9].copy()
    for _ in range(20):
        action = kin.to_action(observation, start) if compensate else np.zeros(9)
        observation, *_ = env.step(action)
    print(f"{'gravity feed-forward' if compensate else 'zero velocity       '}: joint drift after 20 steps "
          f"{np.round(observation[:7] - start[:7], 3)} rad")
print("gravity torques at the start pose (N m):", kin.gravity(kitchen.object_qpos(start_observation))[:7].round(1))
"""),
md(r"""
The observation (30 numbers, the positions of D4RL's kitchen observation) holds the 9 robot joint angles and the
21 joint positions of the kitchen's parts, and no velocities. The controller copies them into its private model,
so it knows where every handle is. One damped least-squares step of the end effector towards the microwave
handle:

$$\Delta q = J^\top \bigl(J J^\top + \lambda^2 I\bigr)^{-1} e ,$$

with $J$ the Jacobian of the end-effector site (position and, weighted, orientation rows) and $e$ the error. The
start pose sits just past joint 2's lower limit, so a joint that would be pushed past its limit is dropped from
$J$ and the step solved again:
"""),
code(r"""
env = gym.make(kitchen.ENV_ID)
observation, _ = env.reset(seed=0)
qpos = kitchen.object_qpos(observation)           # robot 9 + objects 21, from the observation
ee, axes = kin.ee(qpos)
handle = kin.site_pos("microhandle_site", qpos)
print("end effector", ee.round(3), " microwave handle", handle.round(3))
print("joint 2 at", qpos[1].round(3), "limit", kin.model.jnt_range[1].round(4))
targets = kin.ik_step(qpos, handle, axes=kitchen.FORWARD, max_step=0.07)
print("joint step dq:", (targets - qpos[:7]).round(3),
      "(joint 2 left out of the solve; its target only clipped back inside its limit)")
"""),
md(r"""
Each subtask is a phase machine over these tools (`dtp_course/demonstrators/kitchen.py`): **microwave** and
**slide cabinet** grip the handle and drive it to where it *would be* with the part's joint a little further
open; **light switch** pushes the lever; the **burners** grip a knob and turn the wrist; the **kettle** is gripped,
lifted, carried and set down. A `KitchenDemonstrator(tasks)` chains them. The success rates, 20 seeded episodes
each, no action noise (`python benchmarks/kitchen_controllers.py --episodes 20`):
"""),
code(r"""
controllers = pd.read_csv(RESULTS / "kitchen_controllers_noise0.csv")
controllers[["tasks", "episodes", "success_rate", "per_task", "mean_steps"]]
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
def chain_frames(tasks, seed=0, every=50, size=200):
    env = gym.make(kitchen.ENV_ID, render_mode="rgb_array", width=size, height=size)
    demonstrator = kitchen.KitchenDemonstrator(tasks)
    demonstrator.start_episode(np.random.default_rng(seed))
    observation, _ = env.reset(seed=seed)
    frames, done = [], []
    for t in range(env.spec.max_episode_steps):
        if t % every == 0:
            frames.append((t, env.render()))
        observation, reward, terminated, truncated, info = env.step(demonstrator(observation))
        done = info["episode_task_completions"]
        if terminated or truncated:
            frames.append((t + 1, env.render()))
            break
    env.close()
    return frames, list(done)

frames, done = chain_frames(kitchen.TARGET_TASKS)
fig, axes = plt.subplots(1, len(frames), figsize=(1.8 * len(frames), 2.2))
for ax, (t, frame) in zip(axes, frames):
    ax.imshow(frame)
    ax.set_xticks([]), ax.set_yticks([])
    ax.set_title(f"step {t}", fontsize=8)
fig.suptitle(f"Scripted chain, seed 0: completed {done}", fontsize=9)
fig.tight_layout()
"""),
md(r"""
## Section 2 · The `complete`, `partial` and `mixed` datasets

D4RL's kitchen data are human teleoperation, cut into three sets: *complete* (the four target tasks, microwave →
kettle → light switch → slide cabinet, in order), *partial* (some demonstrations solve that target set, the others
do other subtasks) and *mixed*. D4RL evaluates *mixed* on a **different target set**: microwave, kettle, bottom
burner and light switch (its `kitchen-mixed-v0` env is `KitchenMicrowaveKettleBottomBurnerLightV0`), and no
demonstration in it does all four. Ours follow the same definitions with the scripted controllers, recorded
**DART-style** (Laskey et al. 2017): the env is stepped with the demonstrator's action plus a slowly varying
perturbation, and the data store the demonstrator's *clean* action for the state actually reached, so the data
show how to get back to the path.

- *complete* (`complete-v1`): rollouts that finished all four targets, each going on after the fourth until
  its controller has finished (Section 3 counts those steps and says why they matter);
- *partial* (`partial-v0`): half the rollouts attempt the four targets (the table below gives the share that
  finish all four), half do three targets plus one of the bottom burner, top burner and hinge cabinet;
- *mixed* (`mixed-400-v1`, env `dtp/FrankaKitchenMixed-v0`): three of the mixed targets and one of the top
  burner, slide cabinet and hinge cabinet, done in the kitchen's fixed order (microwave, kettle, bottom burner,
  top burner, light switch, slide cabinet, hinge cabinet); any rollout that finished all four targets is dropped.
  400 demonstrations, about D4RL's 137k steps; its first 100 are the set `mixed-v1`.

The reward is 1 on the step a target task completes (each once); at evaluation the episode ends when all four
are done. The references are D4RL's, 0 and 4 tasks, so the score is $25 \times$ tasks completed.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
start = time.perf_counter()
datasets = {kind: load_dataset(DATA_IDS[kind], progress=False) for kind in KINDS}
print(f"loaded (made if missing) in {time.perf_counter() - start:.0f} s")
pd.DataFrame([{"dataset": d.dataset_id, "episodes": d.n_episodes, "steps": len(d),
               "mean tasks done": d.episode_returns().mean(), "share with all 4": (d.episode_returns() == 4).mean()}
              for d in datasets.values()]).round(2)
"""),
code(r"""
# NBVAL_CHECK_OUTPUT
print("complete: all episodes return 4:", bool(np.all(datasets["complete"].episode_returns() == 4)))
print("mixed: no episode returns 4:   ", bool(np.all(datasets["mixed"].episode_returns() < 4)))
"""),
md(r"""
## Section 3 · What a task reward does to the weights

With $\gamma = 1$ the return of a step is the number of target tasks still to be completed in its episode: on
*complete* the microwave's steps have $R = 4$ and the slide cabinet's $R = 1$. RWDTP scales the returns between
the smallest and the largest in the data, $\tilde R = (R - R_\min) / (R_\max - R_\min)$, before $w = \tilde R^{\,p}$.

Two versions of *complete* differ in one thing: `complete-v0` is recorded in the evaluation env, which stops an
episode on the step that completes its fourth target; `complete-v1` is recorded with that stop switched off, so each demonstration
goes on until its controller has finished (steps with nothing left to do; the cell counts them). **Think first:** in
`complete-v0`, what is $R_\min$, and what weight do the slide cabinet's steps get?
"""),
code(r"""
complete_v0 = load_dataset("dtp/kitchen/complete-v0", progress=False)
rows = []
for data in (complete_v0, datasets["complete"]):
    rtg = returns_to_go(data.rewards, data.episode_starts)
    for p in (1.0, 4.0):
        w = rwdtp_weights(data.rewards, data.episode_starts, gamma=1.0, p=p)
        # the key step in plain numpy: with gamma = 1 the return is the return-to-go, min-max scaled, to the power p
        assert np.allclose(((rtg - rtg.min()) / (rtg.max() - rtg.min())) ** p, w), "the package's weights are these"
        rows.append({"data": data.dataset_id, "R_min": rtg.min(), "p": p, "weight, 1 task left": w[rtg == 1].mean(),
                     "weight, 4 left": w[rtg == 4].mean(), "share of 1-left steps at weight 0": (w[rtg == 1] == 0).mean(),
                     "steps with 0 left per episode": (rtg == 0).sum() / data.n_episodes})
weights_table = pd.DataFrame(rows)
weights_table.round(4)
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
v0, v1 = (weights_table[(weights_table["data"] == d) & (weights_table["p"] == 1.0)].iloc[0]
          for d in ("dtp/kitchen/complete-v0", DATA_IDS["complete"]))
display(Markdown(
    f"In `complete-v0` the smallest return is **{v0['R_min']:.0f}**, so the slide cabinet's steps get "
    f"$\\tilde R = 0$: **{v0['share of 1-left steps at weight 0']:.0%}** of them have weight 0 for every $p > 0$, and "
    f"RWDTP does not fit them at all. In `complete-v1` the tail holds $R = {v1['R_min']:.0f}$, and the slide "
    f"cabinet's steps weigh **{v1['weight, 1 task left']:.3f}** at $p = 1$, a quarter of the microwave's "
    f"({v1['weight, 4 left']:.3f}). Section 5 tests what that changes."))
rtg = returns_to_go(datasets["complete"].rewards, datasets["complete"].episode_starts)   # for Exercise 2
"""),
md(r"""
RCDTP reads the same count as its return-to-go: "four tasks to go" is the start, "one to go" the slide cabinet.

## Section 4 · Live fits on *complete*, test episodes

The live run fits both policies on *complete* with the settings chosen on validation episodes (Section 5) and
plays them on a small test block.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
validation = pd.read_csv(RESULTS / "kitchen_validation.csv")
best = validation.loc[validation.groupby(["dataset_id", "algorithm"])["score"].idxmax()]
chosen = {(row.dataset_id, row.algorithm): json.loads(row.key) for row in best.itertuples()}
complete = DATA_IDS["complete"]
rw_p, rc_rule = chosen[(complete, "rwdtp")]["p"], chosen[(complete, "rcdtp")]["target"]
print(f"chosen on validation for complete: RWDTP p = {rw_p}, RCDTP start target {rc_rule}")
policies = {"RWDTP": RWDTP(gamma=1.0, p=rw_p, n_estimators=pick(100, 20), max_depth=11, max_bin=64, seed=0,
                           verbose=False),
            "RCDTP": RCDTP(n_estimators=pick(1000, 20), max_depth=6, max_bin=64, seed=0, verbose=False)}
for name, policy in policies.items():
    print(f"{name} settings:", {k: v for k, v in policy.get_params().items() if k != "verbose"})
data = datasets["complete"]
live = []
for name, policy in policies.items():
    policy.fit(data)
    target = start_target(data, rc_rule) if name == "RCDTP" else None
    result = evaluate(policy, data, episodes=TEST_EPISODES, seed=TEST_SEED, target_return=target, progress=False)
    live.append({"policy": name, "fit s": policy.fit_time_, "tasks done": result.mean_return,
                 "score": result.mean_score, "± se": result.score_sem})
grid_fit0 = pd.read_csv(RESULTS / "kitchen_test.csv").query("dataset_id == @complete and fit == 0")
live = pd.DataFrame(live)
live["grid fit 0, 50 episodes"] = [grid_fit0.loc[grid_fit0["algorithm"] == name.lower(), "score"].mean()
                                   for name in live["policy"]]
same_target = validation[(validation["dataset_id"] == complete) & (validation["algorithm"] == "rcdtp")]
print(f"{TEST_EPISODES} live episodes, the first of the test block; the grid's fit 0 of the same settings played "
      "50 (last column). RCDTP's four validation targets on complete scored "
      + ", ".join(f"{v:.1f}" for v in same_target["score"])
      + (": here its start target made no difference." if same_target["score"].nunique() == 1 else "."))
live.round(2)
"""),
md(r"""
## Section 5 · Under the protocol, beside the paper

`dtp-course reproduce kitchen-validation` tried RWDTP with $p \in \{1, 4\}$ ($\gamma = 1$, K = 100, D = 11) and
RCDTP (K = 1000, D = 6) started at four targets from the data's episode returns, on 20 validation episodes.
`dtp-course reproduce kitchen-test --seeds 0 1 2` fitted the chosen settings and DTP-BC on three data (fit 0 as
stored, fits 1-2 bootstrap resamples of the episodes), 50 test episodes each. Beside the course's three sets the
grid runs two variants, `complete-v0` (no tail) and `mixed-v1` (100 demonstrations), to measure what the tail
and the larger set do. The paper's numbers are on D4RL's human data (quoted, not re-run).
"""),
code(r"""
test = pd.read_csv(RESULTS / "kitchen_test.csv")
table = summarize_fits(test)
table["data"] = table["dataset_id"].str.split("/").str[2]
table["paper (D4RL data)"] = [paper.KITCHEN[KIND_OF[d]][0 if a == "rwdtp" else 1] if a in ("rwdtp", "rcdtp") else np.nan
                              for d, a in zip(table["data"], table["algorithm"])]
order = ["complete-v1", "partial-v0", "mixed-400-v1", "complete-v0", "mixed-v1"]
table["_order"] = table["data"].map(order.index)
table = table.sort_values(["_order", "algorithm"]).drop(columns="_order")
table[["data", "algorithm", "score", "score_std_over_fits", "score_sem", "fits", "episodes", "paper (D4RL data)"]].round(1)
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
rc_validation = validation[validation["algorithm"] == "rcdtp"]
tied = [d.split("/")[2] for d, rows in rc_validation.groupby("dataset_id") if rows["score"].round(6).nunique() == 1]
display(Markdown(
    f"RCDTP's start targets tied on validation on **{len(tied)} of {rc_validation['dataset_id'].nunique()}** sets"
    + (f" ({', '.join(tied)}): there the rule the grid used is the first candidate, a tie-break, not a choice the "
       "validation episodes made: the start target did not change RCDTP's score on those episodes." if tied else ".")))
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
cell = table.set_index(["data", "algorithm"])

def three(data):
    return (f"RWDTP {cell.loc[(data, 'rwdtp'), 'score']:.1f} ± {cell.loc[(data, 'rwdtp'), 'score_std_over_fits']:.1f}, "
            f"RCDTP {cell.loc[(data, 'rcdtp'), 'score']:.1f} ± {cell.loc[(data, 'rcdtp'), 'score_std_over_fits']:.1f}, "
            f"DTP-BC {cell.loc[(data, 'dtp-bc'), 'score']:.1f} ± {cell.loc[(data, 'dtp-bc'), 'score_std_over_fits']:.1f}")

def change(before, after, algorithm):
    a, b = cell.loc[(after, algorithm)], cell.loc[(before, algorithm)]
    verdict = ("up beyond the noise" if beyond_noise(a, b) else "down beyond the noise" if beyond_noise(b, a)
               else "within the noise")
    return f"{algorithm.upper()} {b['score']:.1f} → {a['score']:.1f} ({verdict})"

lines = [f"- *{KIND_OF[data]}* (`{data}`): {three(data)} (paper {paper.KITCHEN[KIND_OF[data]][0]:.0f} / "
         f"{paper.KITCHEN[KIND_OF[data]][1]:.0f})" for data in order[:3]]
lines += ["", "What the two changes to the data did (mean over fits):",
          "- a tail after the last task (`complete-v0` → `complete-v1`): "
          + "; ".join(change("complete-v0", "complete-v1", a) for a in ("rwdtp", "rcdtp", "dtp-bc")) + ";",
          "- four times the demonstrations (`mixed-v1` → `mixed-400-v1`): "
          + "; ".join(change("mixed-v1", "mixed-400-v1", a) for a in ("rwdtp", "rcdtp", "dtp-bc")) + "."]
display(Markdown("Mean over fits ± sd over fits:\n\n" + "\n".join(lines)
                 + "\n\n\"The noise\": two standard errors of the difference of the two means over 3 fits each."))
"""),
md(r"""
Three properties of the data decide these scores. The first two were measured while the datasets were built
(`data/cards/kitchen.md` has the measurements; this lesson does not re-run them):

1. **Recoveries in the data (DART).** Fitted on clean demonstrations only, the trees end beside the microwave
   handle: the data never show a way back.
2. **No velocities in the observation.** With velocities observed, the trees pulled the door far slower than the
   demonstrator (the card's measurement): small velocities go with slow phases in the data, so a slow arm stays slow (the
   "copycat" problem). D4RL's kitchen observation has no velocities either.
3. **The order of subtasks** (next section).

## Section 6 · The order of the subtasks decides *mixed*

A variant of our *mixed* data, `mixed-v0`, differs from D4RL's in two ways: it is scored on the *complete*
target set, and each demonstration does its four subtasks in a **random order**.
`dtp-course reproduce kitchen-mixed` separates the two on the validation block (20 episodes; nothing here looks
at the test block), with RWDTP ($\gamma = 1$, $p = 1$) and RCDTP (start target: the data's best return):

- `mixed-v0`: the complete set's targets, random order;
- `mixed-v1`: D4RL's mixed targets, the kitchen's fixed order (the first 100 demonstrations of the set used
  above);
- `mixed-shuffled-v1`: D4RL's mixed targets, the same kind of draw as `mixed-v1`, random order;

and on `mixed-v1` also D4RL's 280-step episodes beside our 400.

**Think first:** from the start state, what does a policy imitating `mixed-shuffled-v1` see the data do next?
"""),
code(r"""
mixed = pd.read_csv(RESULTS / "kitchen_mixed.csv")
mixed["steps"] = mixed["episode_steps"].fillna(400).astype(int) if "episode_steps" in mixed else 400
mixed["data"] = mixed["dataset_id"].str.split("/").str[2]
mixed.pivot_table(index=["data", "steps"], columns="algorithm", values=["score", "score_sem"]).round(1)
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
cell = mixed.set_index(["data", "steps", "algorithm"])["score"]
def both(data, steps=400):
    return f"{cell.get((data, steps, 'rwdtp'), float('nan')):.1f} / {cell.get((data, steps, 'rcdtp'), float('nan')):.1f}"
sem = mixed.set_index(["data", "steps", "algorithm"])["score_sem"]
gap = {a: cell[("mixed-v1", 400, a)] - cell[("mixed-shuffled-v1", 400, a)] for a in ("rwdtp", "rcdtp")}
clear = all(gap[a] > 2 * np.hypot(sem[("mixed-v1", 400, a)], sem[("mixed-shuffled-v1", 400, a)]) for a in gap)
display(Markdown(
    f"RWDTP / RCDTP on validation episodes: `mixed-v1` **{both('mixed-v1')}**, `mixed-shuffled-v1` "
    f"**{both('mixed-shuffled-v1')}**, `mixed-v0` **{both('mixed-v0')}**; `mixed-v1` with 280-step episodes "
    f"**{both('mixed-v1', 280)}**. "
    + ("Same targets, only the order changed: the fixed order scores more than two standard errors higher for "
       "both policies, so the order decides." if clear else
       "The difference the order makes is within two standard errors for at least one policy here.")))
"""),
md(r"""
With a random order the data leave the start state towards many different parts, and the state says what is done
but not what comes next: a policy that regresses on those actions averages them and heads nowhere. Return weights
cannot help, because every first subtask appears in episodes of every return. With a fixed order the pieces chain
better: the order is shared, so each state has one next part to imitate. (Whether the trees also *stitch*,
finishing more tasks than the data's episodes do, compare Section 5's scores with the data's mean in Section 2's
table.)
We cannot inspect D4RL's human demonstrations here; people doing four subtasks tend to keep a few habitual orders,
which is closer to a fixed order than to a random one. That part is a hypothesis, not a measurement.

## How our data differ from D4RL's

| | D4RL `kitchen-*-v0` | `dtp/kitchen/*` (here) |
|---|---|---|
| demonstrator | humans teleoperating in VR (Relay Policy Learning) | scripted: DLS IK, gravity feed-forward, phase machines |
| variety | many people, many ways, natural recoveries | the same phases every time; DART perturbations with the clean action recorded |
| size | 4k / 137k / 137k steps | 100 / 100 / 400 episodes (their steps: the table of Section 2) |
| *mixed* | human orders, targets microwave, kettle, bottom burner, light switch | the same targets; the kitchen's fixed order |
| episode length | 280 steps | 400 (the steps our chain needs: `mean_steps` in the controllers' table of Section 1) |
| observation | 30 joint positions + a constant 30-dim goal | the same 30 joint positions |

## Takeaways
- Imitating a scripted expert needs recoveries in the data: record the clean action on perturbed states (DART;
  measured in the card, not here).
- A velocity action on a position servo needs gravity feed-forward, or the arm sinks (Section 1).
- Data whose subtasks come in a random order leave the policy no single next step to imitate (Section 6).
- A sparse task reward makes RWDTP's weight and RCDTP's return-to-go a count of tasks still ahead. Min-max
  scaling then gives the steps with the smallest return in the data weight 0: in data whose episodes stop on
  their last task, the whole last subtask (Section 3). Section 5 measures what a tail after it changes, and what
  four times the data change on *mixed*.

## Exercises

### Exercise 1 · When does a task count?

The env counts a task as done when its joints are within `BONUS_THRESH` = 0.3 of the goal. Write
`needed(task, goals)`: the joint value at which a one-joint task first counts, starting from 0, read from a goal
table shaped like `kitchen._GOALS` (task name to `(joint indices, goal values)`). The check tries the kitchen's
table and a table of made-up goals, so read the value from `goals`; do not type it in.
"""),
code(r"""
def check_needed(needed):
    assert np.isclose(needed("microwave", kitchen._GOALS), -0.45), "goal minus 0.3, towards the start (0)"
    assert np.isclose(needed("slide cabinet", kitchen._GOALS), 0.07), "goal minus 0.3, towards the start (0)"
    made_up = {f"task {i}": ([i], [goal]) for i, goal in enumerate(np.random.default_rng(4).uniform(-2, 2, 5).round(2))}
    for task, (_, (goal,)) in made_up.items():
        assert np.isclose(needed(task, made_up), goal - np.sign(goal) * kitchen.BONUS_THRESH), \
            f"{task} (goal {goal}): read the goal from the table you are given"
    print("correct: the microwave counts from -0.45 rad, the slide cabinet from 0.07 m, and made-up goals work too")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
def needed(task, goals):
    raise NotImplementedError("Exercise 1: the joint value at which `task` first counts as completed")

check_needed(needed)
"""),
code(r"""
# Worked solution
def needed(task, goals):
    (index,), (goal,) = goals[task]
    return goal - np.sign(goal) * kitchen.BONUS_THRESH

check_needed(needed)
""", hidden=True),
md(r"""
### Exercise 2 · The weight of the last subtask, with a tail

`complete-v1`'s episodes go on after their last task (Section 3 counts the steps), so the data hold $R = 0$ and
$\tilde R = R / 4$. Write `weight_ratio(rtg, p, tasks_left, reference_left)`: the weight $\tilde R^{\,p}$ of a
step with `tasks_left` tasks left, relative to a step with `reference_left` left, from the returns-to-go `rtg`
(min-max scaled, as RWDTP scales them). The check tries several powers and pairs on complete-v1's `rtg`, and on
made-up returns-to-go that do not start at 0.

**Think first:** with $p = 2$, how much does a step with one task left weigh against one with four left?
"""),
code(r"""
def check_ratio(weight_ratio):
    assert weight_ratio is not None, "write weight_ratio(rtg, p, tasks_left, reference_left) first"
    made_up = np.array([2.0, 3.0, 4.0, 5.0, 6.0])            # returns-to-go from 2 to 6: the scale starts at 2
    for returns, cases in ((rtg, [(2, 1, 4), (1, 2, 4), (3, 1, 3)]), (made_up, [(2, 3, 6), (1, 4, 5)])):
        weights = return_weights(returns, p=1.0)              # (R - R_min) / (R_max - R_min)
        for p, left, reference in cases:
            expected = (weights[returns == left][0] ** p) / (weights[returns == reference][0] ** p)
            assert np.isclose(weight_ratio(returns, p, left, reference), expected), \
                f"p = {p}, {left} left against {reference}: scale R to (R - R_min) / (R_max - R_min) first"
    print(f"correct: with p = 2 a step with one task left weighs {weight_ratio(rtg, 2, 1, 4):.4f} of one with four "
          "left; on complete-v0, without a tail, it would weigh 0")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
weight_ratio = None  # your function
check_ratio(weight_ratio)
"""),
code(r"""
# Worked solution
def weight_ratio(rtg, p, tasks_left, reference_left):
    low, high = rtg.min(), rtg.max()
    scaled = (np.array([tasks_left, reference_left], dtype=float) - low) / (high - low)
    return scaled[0] ** p / scaled[1] ** p


check_ratio(weight_ratio)
""", hidden=True),
md(r"""
## Further reading
- Gupta et al., *Relay Policy Learning* (2019): the kitchen and its human demonstrations.
- Fu et al., *D4RL* (2020), Section 5: the three kitchen datasets.
- Laskey et al., *DART* (2017): noise injection for robust imitation.

## Questions
1. Why do clean demonstrations alone leave the arm stuck beside the microwave handle, and how do DART's perturbed
   rollouts help?
2. Why can observed velocities make a cloned policy slow (the copycat problem)?
3. In shuffled *mixed* data, what does the state fail to tell the policy, and why does a fixed order fix it?
4. Why do the slide cabinet's steps get weight 0 in `complete-v0`, and why does a tail of steps with nothing left
   to do change that?

**Next:** [05 · Maze2d](05_maze2d.ipynb).
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
print(f"this run took {(time.perf_counter() - lesson_start) / 60:.1f} min")
"""),
]
write(sys.argv[1] if len(sys.argv) > 1 else str(Path(__file__).resolve().parents[2] / "notebooks") + "/" + "04_franka_kitchen.ipynb", cells)
