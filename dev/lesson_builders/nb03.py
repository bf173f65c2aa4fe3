import sys; from pathlib import Path; sys.path.insert(0, str(Path(__file__).resolve().parent))
from nbbuild import md, code, write

cells = [
md(r"""
# 03 · Adroit hand: scripted demonstrators, and trees that imitate them

**You need:** [01 · CartPole and Pendulum](01_cartpole_pendulum.ipynb) ([02](02_mujoco_locomotion.ipynb) helps).
**Run time:** about 1½ minutes in full mode on a 2-core CPU with the datasets on disk (one RWDTP fit on the door
data, 10 live test episodes and a few rendered frames; the tables of Section 4 are read from
`results/adroit_validation.csv` and `results/adroit_test.csv`); making the four datasets on first use adds
about a quarter of an hour, once; quick mode about a minute. The last cell prints this run's. **Next:**
[04 · Franka Kitchen](04_franka_kitchen.ipynb). Terms: [glossary](glossary.md). Scores and their ±:
[how to read our numbers](reading_our_numbers.md).

**What you will learn**
- how the Adroit hand is driven: every actuator is a *position servo*; the action in $[-1, 1]$ sets a servo
  target, the arm's servos settle at 2.5 times their control, and the arm needs gravity feed-forward;
- how a scripted controller moves the palm: damped least-squares inverse kinematics on MuJoCo's Jacobian, plus
  grasp phases;
- how RWDTP and RCDTP are chosen on validation episodes and reported on a test block, with three fits per cell,
  on D4RL-style *expert* data made by those controllers;
- why the pen, the paper's fourth task, needs a *learned* demonstrator, and what trees make of its data.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
import time

from dtp_course.config import quick_mode

lesson_start = time.perf_counter()
print("mode:", "quick (DTP_QUICK=1: 4 episodes per dataset, 2 live episodes)" if quick_mode() else "full")
"""),
md(r"""
## Setup
"""),
code(r"""
import json

import gymnasium as gym
import matplotlib.pyplot as plt
import mujoco
import numpy as np
import pandas as pd
from IPython.display import Markdown, display

from dtp_course import RWDTP, evaluate, load_dataset
from dtp_course.config import REPO_ROOT, pick
from dtp_course.demonstrators import adroit
from dtp_course.experiments import paper
from dtp_course.experiments.grid import BLOCKS
from dtp_course.experiments.tables import beyond_noise, summarize_fits

TASKS = ("door", "hammer", "relocate", "pen")
# door, hammer and relocate: scripted demonstrators (Section 1); the pen: a SAC actor trained here (Section 5)
DATASET_IDS = {"door": "dtp/door/expert-v0", "hammer": "dtp/hammer/expert-v0",
               "relocate": "dtp/relocate/expert-v0", "pen": "dtp/pen/expert-v1"}
PEN = json.loads((REPO_ROOT / "data" / "demonstrators" / "pen-sac.json").read_text())
RESULTS = REPO_ROOT / "results"
TEST_SEED = BLOCKS["test"][0]                 # first env seed of the test block
LIVE_EPISODES = pick(10, 2)
"""),
md(r"""
## 1 · Position servos, and a palm that follows inverse kinematics

Each Adroit actuator $i$ drives joint $i$. The env maps an action $a \in [-1, 1]$ to a control in the
actuator's range, $u = \bar u + a\,\Delta u$ (mid-point $\bar u$, half-range $\Delta u$), and the actuator applies
the force

$$F = g\,u + b\,q .$$

The hand's servos have $-g/b = 1$ (fingers $g = 1,\ b = -1$; `data/cards/adroit.md` lists every servo): they come to rest
at $q = u$. The arm's have $g = 500,\ b = -200$, so
**the arm rests at $q = 2.5\,u$**, and only without load: gravity pulls on the arm's vertical slide, and its
servo (stiffness $-b$ = 200 N/m) sags under it (the cell prints by how much). `HandKinematics.to_action` inverts
the servo law and adds the gravity forces (`mujoco.mj_rne` at zero velocity) as feed-forward:
"""),
code(r"""
kin = adroit.HandKinematics("AdroitHandRelocate-v1", adroit.RelocateDemonstrator.arm_joints)
print("rest position per unit of control, q / u = -g / b:",
      {part: round(float(v), 2) for part, v in zip(["arm (ARTx..ARRz)", "wrist", "fingers"], 1 / kin.ctrl_per_rad[[0, 6, 8]])})
q = np.zeros(kin.n_actuators)
gravity = kin.gravity(q)
print("gravity on ARTx, ARTy (vertical), ARTz:", gravity[:3].round(1), "N")
print(f"sag of the vertical slide without feed-forward: {abs(gravity[1]) / 200 * 100:.0f} cm")
targets = np.zeros(kin.n_actuators)
targets[kin.joint("ARRz")] = 0.3          # rad: turn the forearm
print("action for ARRz = 0.3 rad:", kin.to_action(targets, gravity)[kin.joint("ARRz")].round(3))
"""),
md(r"""
The palm (site `S_grasp`) is moved with damped least squares: for a position error $e$ and the palm's Jacobian
$J$ over the arm joints,

$$\Delta q = J^\top \left(J J^\top + \lambda^2 I\right)^{-1} e ,$$

computed on a *private copy* of the model set to the joint angles read from the observation. The damping
$\lambda$ keeps the step small where $J$ is nearly singular. One step of it on relocate (door uses the same
step; hammer steers the hammer's face instead of the palm):
"""),
code(r"""
env = gym.make("AdroitHandRelocate-v1")
observation, _ = env.reset(seed=0)
q = observation[:30]                                  # 6 arm + 24 hand joints
palm = kin.palm(q)                                    # forward kinematics on the private model
ball = palm - observation[30:33]                      # the observation holds palm - ball
jac_pos = np.zeros((3, kin.model.nv))
mujoco.mj_jacSite(kin.model, kin.data, jac_pos, None, kin.palm_site)
J = jac_pos[:, kin.arm]                               # 3 x 8: palm position against arm + wrist joints
error = np.clip(ball + [0, 0, 0.08] - palm, -0.05, 0.05)   # go above the ball, at most 5 cm per axis per step
dq = J.T @ np.linalg.solve(J @ J.T + 0.05**2 * np.eye(3), error)
print("palm", palm.round(3), "ball", ball.round(3))
print("joint step dq:", {joint: round(float(v), 3) for joint, v in zip(adroit.RelocateDemonstrator.arm_joints, dq)})
"""),
md(r"""
Each task's demonstrator is a small state machine over these two tools:
- **relocate**: reach above the ball with the forearm tilted, descend until the ball is 3.5 cm ahead of the palm,
  close the hand, carry the ball so that ball − target → 0;
- **door**: reach the lever, close the hand round it, press it down while the forearm rolls with it until the
  latch passes 1.3 rad, pull the door ajar, let go, go round the door's free edge and push it open from inside;
- **hammer**: grasp the handle near the head, lift, then steer the head's flat face (computed from the observed
  hammer pose) to just in front of the nail on its axis, then through it.

The table is the measured one, 50 seeded episodes per task without action noise; success is the env's
`info["success"]` held for 25 steps (pen 20), as in DAPG/D4RL. `python -m dtp_course.demonstrators.adroit`
rewrites it. The pen's scripted controller only holds the pen still (its row): turning a pen in the fingers is
not a phase machine one writes down, so the pen's data come from a learned policy (Section 5).
"""),
code(r"""
demonstrators = pd.read_csv(RESULTS / "adroit_demonstrators.csv")
demonstrators.drop(columns=["env_id"])
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
def demonstrator_frames(task, seed=3, n_frames=5):
    env = gym.make(adroit.TASKS[task][0], render_mode="rgb_array", width=200, height=200)
    demonstrator = adroit.DEMONSTRATORS[task]()
    demonstrator.start_episode(np.random.default_rng(seed))
    observation, _ = env.reset(seed=seed)
    keep = set(np.linspace(0, env.spec.max_episode_steps - 1, n_frames).astype(int))
    frames, successes = [], 0
    for t in range(env.spec.max_episode_steps):
        if t in keep:
            frames.append((t, env.render()))
        observation, reward, terminated, truncated, info = env.step(demonstrator(observation))
        successes += info["success"]
    steps = env.spec.max_episode_steps
    env.close()
    return frames, successes, steps

frames, successes, steps = demonstrator_frames("relocate")
fig, axes = plt.subplots(1, len(frames), figsize=(2 * len(frames), 2.3))
for ax, (t, frame) in zip(axes, frames):
    ax.imshow(frame)
    ax.set_xticks([]), ax.set_yticks([])
    ax.set_title(f"step {t}", fontsize=9)
fig.suptitle(f"Scripted relocate demonstrator (env seed 3): ball within 10 cm of the target on {successes} of {steps} steps")
fig.tight_layout()
"""),
md(r"""
## 2 · The `expert-v0` datasets

D4RL's Adroit *expert* sets are rollouts of DAPG policies (RL fine-tuned from 25 human demonstrations), 5000
episodes each. Ours are rollouts of the scripted controllers above with Gaussian action noise (std 0.02),
200-step episodes, 1000 per task in full mode (200k steps; 4 in quick mode). The pen's, `dtp/pen/expert-v1`, are
2000 episodes of 100 steps of the SAC actor of Section 5, each action a sample of its own Gaussian, as SAC acts.
The reference scores are measured as D4RL's were: a uniformly random policy (0) and the demonstrator without noise
(100). On our scale 100 means "as good as our demonstrator"; D4RL's scale (100 = DAPG's expert) is the paper's.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
start = time.perf_counter()
datasets = {task: load_dataset(DATASET_IDS[task], progress=False) for task in TASKS}
print(f"loaded (made if missing) in {time.perf_counter() - start:.0f} s")
pd.DataFrame([{"dataset": d.dataset_id, "episodes": d.n_episodes, "steps": len(d),
               "obs dim": d.observations.shape[1], "act dim": d.actions.shape[1],
               "mean return": d.episode_returns().mean(), "random ref": d.ref_min_score,
               "demonstrator ref": d.ref_max_score} for d in datasets.values()]).round(1)
"""),
md(r"""
## 3 · The settings, chosen on validation episodes

RWDTP weights each sample by its scaled return to the power $p$, $w_n = \tilde R_n^{\,p}$; $p = 0$ weighs every
sample the same (DTP-BC, behaviour cloning with trees). `dtp-course reproduce adroit-validation` tried
$p \in \{0, 1, 4\}$ for RWDTP (the paper's K = 50 trees of depth 11, $\gamma = 1$) and four start-target rules
for RCDTP (K = 300, depth 6), each read from the data's episode returns alone, on 20 validation episodes per
cell.

**Think first:** expert data hold few bad episodes to down-weight. Which $p$ do you expect to win?

The validation scores, and what the highest of them chose:
"""),
code(r"""
validation = pd.read_csv(RESULTS / "adroit_validation.csv")
validation["task"] = validation["dataset_id"].str.split("/").str[1]
validation["candidate"] = np.where(validation["algorithm"] == "rwdtp",
                                   "p = " + validation["settings"].map(lambda s: str(json.loads(s).get("p"))),
                                   "target " + validation["target"].astype(str))
assert set(validation["task"]) == set(TASKS), "run `dtp-course reproduce adroit-validation` to the end first"
display(validation.pivot_table(index=["algorithm", "candidate"], columns="task", values="score").round(1))
best = validation.loc[validation.groupby(["dataset_id", "algorithm"])["score"].idxmax()]
chosen = {(row.task, row.algorithm): row.candidate for row in best.itertuples()}
for algorithm in ("rwdtp", "rcdtp"):   # the settings every candidate of a policy shares (K, D, ...)
    shared = json.loads(validation[validation["algorithm"] == algorithm]["settings"].iloc[0])
    print(f"{algorithm.upper()} settings besides the candidates:", {k: v for k, v in shared.items() if k != "p"})
chosen
"""),
md(r"""
The live fit: RWDTP on the door data with the chosen $p$, then a few test-block episodes (the same env seeds the
grid's test rows start with).
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
door_settings = {key: value for key, value in json.loads(best.set_index(["task", "algorithm"])
                                                        .loc[("door", "rwdtp"), "settings"]).items()}
print("RWDTP on door:", door_settings)
policy = RWDTP(**door_settings, seed=0, verbose=False).fit(datasets["door"])
live = evaluate(policy, datasets["door"], episodes=LIVE_EPISODES, seed=TEST_SEED, progress=False)
display(Markdown(f"Fitted in **{policy.fit_time_:.0f} s** on {len(datasets['door']):,} steps; "
                 f"{LIVE_EPISODES} test episodes score **{live.mean_score:.1f} ± {live.score_sem:.1f}** "
                 f"(our scale, ± standard error over the episodes)."))
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
def frames_of(policy, env_id, seed, n_frames=4):
    # Frames at t = 0, T/3, 2T/3, T of one episode, and the episode's return.
    env = gym.make(env_id, render_mode="rgb_array", width=200, height=200)
    observation, _ = env.reset(seed=seed)
    policy.reset()
    steps = env.spec.max_episode_steps
    keep = set(np.linspace(0, steps - 1, n_frames).astype(int))
    frames, episode_return = [], 0.0
    for t in range(steps):
        if t in keep:
            frames.append(env.render())
        observation, reward, *_ = env.step(policy.act(observation[None])[0])
        policy.observe(np.array([reward]))
        episode_return += reward
    env.close()
    return frames, episode_return

frames, episode_return = frames_of(policy, adroit.TASKS["door"][0], TEST_SEED)
fig, axes = plt.subplots(1, 4, figsize=(8, 2.3))
for ax, frame, t in zip(axes, frames, ["0", "T/3", "2T/3", "T"]):
    ax.imshow(frame)
    ax.set_xticks([]), ax.set_yticks([])
    ax.set_title(f"t = {t}", fontsize=8)
fig.suptitle(f"RWDTP on door, first test episode: return {episode_return:.0f} "
             f"(demonstrator's mean {demonstrators.set_index('task').loc['door', 'mean_return']:.0f})")
fig.tight_layout()
"""),
md(r"""
## 4 · Under the protocol, beside the paper

`dtp-course reproduce adroit-test --seeds 0 1 2` fitted the chosen settings, and DTP-BC, on three datasets per cell:
fit 0 is the data as stored, fits 1 and 2 are bootstrap resamples of its episodes. Each fit plays the 50
episodes of the test block, on which nothing above was chosen (Section 3's live run only replays the first
few). `score` is the mean over fits, `score_std_over_fits`
their spread, `score_sem` the mean standard error over episodes (see
[how to read our numbers](reading_our_numbers.md)). The paper's numbers are on D4RL's data and scale:
**quoted, not rerun**.
"""),
code(r"""
test = pd.read_csv(RESULTS / "adroit_test.csv")
table = summarize_fits(test)
table["task"] = table["dataset_id"].str.split("/").str[1]
assert len(table) == 3 * len(TASKS) and (table["fits"] == 3).all(), "run `dtp-course reproduce adroit-test` to the end first"
table["setting"] = [chosen.get((t, a), "p = 0.0") for t, a in zip(table["task"], table["algorithm"])]
table["paper (D4RL scale)"] = [paper.tree_score(paper.ADROIT.get(t), a) for t, a in zip(table["task"], table["algorithm"])]
table = table.drop(columns="dataset_id").set_index(["task", "algorithm"])
table.round(2)
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
fig, ax = plt.subplots(figsize=(8, 3.5))
algorithms = ["dtp-bc", "rwdtp", "rcdtp"]
for i, algorithm in enumerate(algorithms):
    part = table.xs(algorithm, level="algorithm").reindex(list(TASKS))
    ax.bar(np.arange(len(TASKS)) + 0.27 * (i - 1), part["score"], width=0.27, yerr=part["score_std_over_fits"],
           capsize=3, label=algorithm.upper())
ax.axhline(100, color="grey", lw=0.8, ls="--")
ax.set(xticks=range(len(TASKS)), xticklabels=TASKS, ylabel="normalized score (our scale)",
       title="Test block, 3 fits per bar; error bars: std over fits; dashed: our demonstrator (pen: SAC actor)")
ax.legend()
fig.tight_layout()
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
def sentence(task):
    rw, rc, bc = (table.loc[(task, a)] for a in ("rwdtp", "rcdtp", "dtp-bc"))
    return (f"- **{task}**: RWDTP {rw['score']:.1f} ± {rw['score_std_over_fits']:.1f}, RCDTP {rc['score']:.1f} ± "
            f"{rc['score_std_over_fits']:.1f}, DTP-BC {bc['score']:.1f} ± {bc['score_std_over_fits']:.1f} on our scale "
            f"(± std over fits); on D4RL's scale RWDTP / RCDTP {rw['score_d4rl']:.1f} / {rc['score_d4rl']:.1f}, "
            f"the paper's on D4RL's data {rw['paper (D4RL scale)']:.1f} / {rc['paper (D4RL scale)']:.1f}.")

display(Markdown("\n".join(sentence(task) for task in TASKS)))
"""),
md(r"""
**Reading the table.** Our 100 is our scripted demonstrator; D4RL's 100 is DAPG's expert, and the paper's
numbers are on that scale. `score_d4rl` puts our policies on it with D4RL's published references. Where our
demonstrator is slower than DAPG's (it opens the door late, after pressing the latch and going round the door),
it is worth less than 100 there. Our demonstrators on D4RL's scale, from their mean returns in Section 1 (the
pen: the SAC actor's, Section 5):
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
demo_return = {**demonstrators.set_index("task")["mean_return"], "pen": PEN["expert"]["return_mean"]}
display(Markdown(", ".join(f"{task} **{paper.d4rl_score(DATASET_IDS[task], [demo_return[task]])[0]:.1f}**"
                           for task in TASKS) + " (D4RL scale; 100 = DAPG's expert)."))
"""),
md(r"""
So compare the paper's numbers with `score_d4rl`, and read `score` as "how well the trees imitate our
controller". Two of the paper's claims can be checked on our data: do the trees match their demonstrator on
expert data (how close is `score` to 100 on each task?), and does weighting by return ($p > 0$) help on data
that are nearly all good? Where validation chose $p = 0$, RWDTP *is* DTP-BC (the same fits, the same rows), so
only the tasks where it chose $p > 0$ can answer the second:
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
weighted = [task for task in TASKS if chosen[(task, "rwdtp")] != "p = 0.0"]
lines = [f"- **{task}** ({chosen[(task, 'rwdtp')]}): RWDTP {table.loc[(task, 'rwdtp'), 'score']:.1f} against DTP-BC "
         f"{table.loc[(task, 'dtp-bc'), 'score']:.1f}, "
         + ("above it beyond the noise" if beyond_noise(table.loc[(task, "rwdtp")], table.loc[(task, "dtp-bc")])
            else "below it beyond the noise" if beyond_noise(table.loc[(task, "dtp-bc")], table.loc[(task, "rwdtp")])
            else "within the noise")
         for task in weighted]
lines.append("\n\"The noise\": two standard errors of the difference of the two means over 3 fits each (the sd over "
             "fits, divided by √3), on the same 50 test episodes.")
display(Markdown("\n".join(lines) if lines else "Validation chose $p = 0$ on every task: on these data, weighting "
                 "by return did not beat plain behaviour cloning on the validation block."))
"""),
md(r"""

## 5 · The pen: a learned demonstrator

The paper's fourth Adroit task turns a pen in the hand to a random goal orientation. Our scripted controller only
holds the pen (Section 1's table: no success), and data from a demonstrator that does not do the task cannot test
whether trees can learn it. So the pen's demonstrator is learned: soft actor-critic (SAC, the algorithm behind
D4RL's locomotion data, `dtp-course demonstrators train pen`) on the 100-step pen episodes and their dense reward,
one gradient step per env step. Its learning curve (mean return of 10 noise-free episodes every 10k steps):
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
curve = pd.read_csv(REPO_ROOT / "data" / "demonstrators" / "pen-sac-curve.csv")
fig, ax = plt.subplots(figsize=(7, 3))
ax.plot(curve["step"] / 1e3, curve["eval_return_mean"], lw=1)
ax.axvline(PEN["expert"]["step"] / 1e3, color="C1", ls="--", lw=1, label="exported actor")
ax.axhline(paper.D4RL_REFERENCES["pen"][1], color="grey", ls=":", lw=1, label="D4RL's expert reference return")
ax.set(xlabel="env steps (thousands)", ylabel="return, 10 episodes", title="SAC on the pen (seed 0)")
ax.legend(fontsize=8)
fig.tight_layout()
"""),
md(r"""
The return is noisy from one evaluation to the next, and a return is not a success: the task counts an episode
as solved when the pen stays at the goal orientation for 20 steps. So the actor was chosen as the grids choose
settings: of the saved actors with the best training evaluations, the one with the highest success rate over
one block of env seeds, reported on another block that nothing chose on (the best of several on one block
flatters that block):
"""),
code(r"""
candidates = (pd.DataFrame(PEN["expert"]["candidates"]).T.rename_axis("env steps")
              .rename(columns={"success_rate": "success (choosing block)", "return_mean": "return (choosing block)"}))
display(candidates.sort_index())
expert = PEN["expert"]
display(Markdown(
    f"{len(candidates)} candidates, {PEN['evaluation']['choosing_block']['episodes']} episodes each on the choosing "
    f"block. Chosen: the actor at **{expert['step'] // 1000}k** steps, success **{expert['choosing_block']['success_rate']:.0%}** on "
    f"the choosing block and **{expert['success_rate']:.0%}** of the {PEN['evaluation']['test_block']['episodes']} "
    f"test-block episodes (return {expert['return_mean']:.0f}; D4RL's expert reference is "
    f"{paper.D4RL_REFERENCES['pen'][1]:.0f})."))
"""),
md(r"""
An expert that turns the pen in a fraction of its episodes (the rate above): weaker than DAPG's, but doing the
task. Its data are what the
pen row of Section 4 is fitted on. What the pen row asks is whether trees imitate a dexterous, learned policy
(24 actions, sampled with the actor's own noise) as well as they imitate the scripted arm-and-grasp controllers.

## How our demonstrations differ from D4RL's

| | D4RL `*-expert-v1` | `dtp/*/expert-v0` (here) |
|---|---|---|
| demonstrator | DAPG policy: RL fine-tuned from 25 human teleoperated demonstrations | scripted: palm IK + grasp phases, in `dtp_course/demonstrators/adroit.py`; nothing human, nothing trained |
| solves the task | yes (reference 100 = that expert) | door, hammer and relocate yes (table in Section 1); pen: a SAC actor trained here, part of the episodes (Section 5) |
| action noise | the policy's own Gaussian | Gaussian, std 0.02 (pen: the SAC actor's own Gaussian) |
| episodes | 5000 | 1000 in full mode (pen 2000), 4 in quick mode |
| lengths | 200 (pen 100) | 200 (pen 100) |
| env | mujoco-py Adroit v0 | gymnasium-robotics `AdroitHand*-v1`, MuJoCo 3 |

A scripted demonstrator is far more regular than DAPG's: the same phases in the same order every episode, so its
data cover a thin tube of states. That makes imitation easy where it works, and gives no data on how to recover
where it does not. The card `data/cards/adroit.md` records how the controllers and the datasets were built.

## Takeaways
- Adroit's actions are servo targets; the arm's servos rest at 2.5x their control and sag under the hand's weight
  without gravity feed-forward. Getting that right is the first step of any scripted or learned controller.
- Damped least squares on `mj_jacSite` moves the palm where you want it; the scripted demonstrators add
  task phases on top of it (`data/cards/adroit.md` tells how each was built).
- On expert data the trees imitate the demonstrator; return weighting can still prefer its better episodes.
  Section 4 says on which tasks that beat plain cloning, how close the trees come on each task, and how much the
  score moves from one fit of the data to another.
- Settings are chosen on validation episodes and reported on a test block: Section 3's choice was made without
  looking at Section 4.

## Exercises

### Exercise 1 · Where does the arm rest?

A servo with force $F = g\,u + b\,q$ comes to rest (no load) where $F = 0$. Write `rest_position(g, b, u)` and
check it on the arm's servo ($g = 500$, $b = -200$) and a finger's ($g = 1$, $b = -1$).
"""),
code(r"""
def check_rest(function):
    assert function is not None, "define rest_position first"
    assert np.isclose(function(500, -200, 0.4), 1.0), "the arm rests at 2.5 u"
    assert np.isclose(function(1, -1, 0.4), 0.4), "the hand rests at u"
    print("correct: q = -g u / b")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
rest_position = None  # your code: def rest_position(g, b, u): ...
check_rest(rest_position)
"""),
code(r"""
# Worked solution
def rest_position(g, b, u):
    return -g * u / b

check_rest(rest_position)
""", hidden=True),
md(r"""
### Exercise 2 · Damped least squares against plain least squares

With damping $\lambda \to 0$ the step becomes the minimum-norm least-squares solution of $J\,\Delta q = e$.
Compute that solution for Section 1's `J` and `error` with `np.linalg.lstsq` and store it in `your_step`.
**Think first:** is
the damped step shorter or longer?
"""),
code(r"""
def check_lstsq(step):
    assert step is not None, "set your_step first"
    expected = np.linalg.pinv(J) @ error
    assert np.allclose(step, expected, atol=1e-6), "solve J dq = error in the least-squares sense (numpy.linalg)"
    print(f"correct: |plain| = {np.linalg.norm(step):.4f}, |damped| = {np.linalg.norm(dq):.4f} rad")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
your_step = None  # your code
check_lstsq(your_step)
"""),
code(r"""
# Worked solution
check_lstsq(np.linalg.lstsq(J, error, rcond=None)[0])
""", hidden=True),
md(r"""
### Exercise 3 · Fits or episodes?

For each task in Section 4's `table`, is RWDTP's spread over fits (`score_std_over_fits`) larger than its
standard error over episodes (`score_sem`)? Return a dict task → bool.
"""),
code(r"""
def check_spread(answer):
    assert answer is not None, "set your_answer first"
    rw = table.xs("rwdtp", level="algorithm")
    expected = {task: bool(rw.loc[task, "score_std_over_fits"] > rw.loc[task, "score_sem"]) for task in TASKS}
    assert answer == expected, "compare the two columns of the rwdtp rows"
    print("correct:", expected)
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
your_answer = None  # your code
check_spread(your_answer)
"""),
code(r"""
# Worked solution
rw = table.xs("rwdtp", level="algorithm")
check_spread({task: bool(rw.loc[task, "score_std_over_fits"] > rw.loc[task, "score_sem"]) for task in TASKS})
""", hidden=True),
md(r"""
Where the spread over fits is clearly the larger, the data (not the episodes) are the main source of
uncertainty, and more episodes would not narrow it. With 3 fits an sd is itself rough, so "clearly" needs a wide
margin: compare the two columns task by task.

## Questions
1. Why does every Adroit actuator need a servo target rather than a torque, and what does that change for a
   scripted controller?
2. Why can a tree policy fitted to a demonstrator's data not be expected to beat it, and when could it?
3. Why is a score of 100 on our scale not comparable with the paper's 100?
4. The pen's expert fails in many of its episodes (Section 5). Could a tree policy fitted to its data succeed
   more often? What in RWDTP's weights could make that possible, and what in expert data makes it hard?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
print(f"this run: {(time.perf_counter() - lesson_start) / 60:.1f} minutes")
"""),
md(r"""
**Next:** [04 · Franka Kitchen](04_franka_kitchen.ipynb).
"""),
]
write(sys.argv[1] if len(sys.argv) > 1 else str(Path(__file__).resolve().parents[2] / "notebooks") + "/" + "03_adroit.ipynb", cells)
