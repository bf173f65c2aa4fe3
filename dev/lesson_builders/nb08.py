import sys; from pathlib import Path; sys.path.insert(0, str(Path(__file__).resolve().parent))
from nbbuild import md, code, write

cells = [
md(r"""
# 08 · Delayed rewards: what happens when the reward only arrives at the end?

**You need:** [02 · MuJoCo locomotion](02_mujoco_locomotion.ipynb). **Run time:** about 2 minutes in full mode on
a 2-core CPU with the dataset on disk (six fits on hopper's medium-replay set and 10 live test episodes
each; the grid of Section 3 is read from `results/delayed_test.csv`); quick mode about a minute. The last
cell prints this run's. **Next:** [09 · The return power p](09_return_power_p.ipynb). Terms:
[glossary](glossary.md). Scores and their ±: [how to read our numbers](reading_our_numbers.md).

**What you will learn**
- the paper's delayed-reward test: every episode's total reward is moved onto its last step, so the data say
  *how good* an episode was but not *when* it went well or badly;
- why, from the formulas alone, that leaves DTP-BC untouched, turns RWDTP's weights into one weight per episode,
  and turns RCDTP's return-to-go into an episode label;
- what the three policies do on the four hopper sets under the held-out protocol, beside the paper.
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

The settings are the ones chosen for each set on validation episodes with the *original* rewards
(`results/table1_validation.csv` and `results/table1_size_validation.csv`, lesson 02); the delayed-reward fits
reuse them, as the paper does.
"""),
code(r"""
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from IPython.display import Markdown, display

from dtp_course import RCDTP, RWDTP, evaluate, load_dataset
from dtp_course.config import REPO_ROOT, pick
from dtp_course.experiments import grids, paper
from dtp_course.experiments.grid import BLOCKS, committed_results, start_target
from dtp_course.experiments.settings import LOCOMOTION
from dtp_course.experiments.tables import beyond_noise, planned_rows, summarize_fits
from dtp_course.returns import delay_rewards, discounted_returns, return_weights, returns_to_go

DATA_ID = "dtp/hopper/medium-replay-v1"
TEST_SEED = BLOCKS["test"][0]
LIVE_EPISODES = pick(10, 2)
with committed_results():   # the committed choice of both validation stages (lesson 02)
    chosen = grids.table1_chosen()
SETTINGS = {"rwdtp": {**LOCOMOTION.tree("rwdtp"), **chosen[(DATA_ID, "rwdtp")]},
            "rcdtp": {**LOCOMOTION.tree("rcdtp"), **chosen[(DATA_ID, "rcdtp")]}}
SETTINGS["dtp-bc"] = {**SETTINGS["rwdtp"], "p": 0.0}
for name, settings in SETTINGS.items():
    print(f"{name}: {settings}")
replay = load_dataset(DATA_ID)
replay
"""),
md(r"""
## 1 · The transformation, and what each policy sees

`delay_rewards` puts each episode's sum of rewards on its last step and zeros elsewhere. For an episode of
length $T$ with return $G = \sum_{k=0}^{T-1} r_k$, the delayed rewards are $r'_t = 0$ for $t < T-1$ and
$r'_{T-1} = G$. Then, with $\gamma = 1$:

- RWDTP's return $R_t = \sum_{k \ge t} r'_k = G$ for every step. Before, $R_t$ was the reward still ahead, so
  the last steps of *every* episode had returns near 0 and weights near 0; after, every step of an episode gets
  its episode's weight, and the min-max scaling now runs from the worst episode's $G$ (weight 0) to the best's
  (weight 1). Samples are ranked by how good their episode was, no longer by how much of it was still ahead.
  With $\gamma < 1$, $R_t = \gamma^{T-1-t} G$ also favours late steps;
- RCDTP's return-to-go feature $\hat R_t = G$ for the whole episode: it no longer says how much reward is *left*;
  the feature that conditions the policy becomes an episode label;
- DTP-BC ($p = 0$): weight 1 everywhere, before and after.

The key step in plain numpy, checked against the package:
"""),
code(r"""
def delay_by_hand(rewards, episode_starts):
    starts = np.flatnonzero(episode_starts)
    ends = np.append(starts[1:], len(rewards)) - 1            # last step of each episode
    delayed = np.zeros(len(rewards))
    delayed[ends] = np.add.reduceat(rewards, starts)          # each episode's sum on its last step
    return delayed

delayed_rewards = delay_by_hand(replay.rewards, replay.episode_starts)
print("same as dtp_course.returns.delay_rewards:",
      np.allclose(delayed_rewards, delay_rewards(replay.rewards, replay.episode_starts)))
delayed = replay.with_rewards(delayed_rewards)
"""),
code(r"""
# NBVAL_CHECK_OUTPUT
print("episode returns unchanged:", np.allclose(replay.episode_returns(), delayed.episode_returns()))
"""),
md(r"""
**Think first:** in the plot below, how will RWDTP's weight along the episode look after delaying: falling
towards the end, as before, or flat?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
lengths = np.diff(np.append(np.flatnonzero(replay.episode_starts), len(replay)))
episode = int(np.argmax(lengths > pick(200, 20)))              # the first episode longer than 200 steps
first = int(np.flatnonzero(replay.episode_starts)[episode])
end = first + int(lengths[episode])
gamma, p = SETTINGS["rwdtp"]["gamma"], SETTINGS["rwdtp"]["p"]
fig, axes = plt.subplots(1, 3, figsize=(15, 3))
for data, label in ((replay, "original"), (delayed, "delayed")):
    axes[0].plot(data.rewards[first:end], label=label)
    weights = return_weights(discounted_returns(data.rewards, data.episode_starts, gamma=gamma), p=p)
    axes[1].plot(weights[first:end], label=label)
    axes[2].plot(returns_to_go(data.rewards, data.episode_starts)[first:end], label=label)
axes[0].set(title="reward per step", xlabel="step in episode", ylabel="reward")
axes[1].set(title=f"RWDTP weight (gamma = {gamma:g}, p = {p:g})", xlabel="step in episode", ylabel="weight w")
axes[2].set(title="RCDTP return-to-go feature", xlabel="step in episode", ylabel="return-to-go")
for ax in axes:
    ax.legend()
fig.suptitle(f"One episode of {DATA_ID} ({end - first} steps)")
fig.tight_layout()
"""),
md(r"""
## 2 · Live: the three policies, both reward versions

Each policy is fitted on the original and on the delayed rewards, and every fit is scored on the env's true
rewards, on the first episodes of the test block. RCDTP starts at the target its chosen rule reads from the
data; the target then counts down by the *true* rewards, which are not delayed. A policy trained on delayed
rewards is asked to act under a rule it never saw in training: that mismatch is part of what the experiment
measures.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
rows = []
for algorithm in ("dtp-bc", "rwdtp", "rcdtp"):
    settings = dict(SETTINGS[algorithm])
    rule = settings.pop("target", None)
    for label, data in (("original", replay), ("delayed", delayed)):
        Policy = RCDTP if algorithm == "rcdtp" else RWDTP
        policy = Policy(**settings, seed=0, verbose=False).fit(data)
        target = start_target(data, rule) if algorithm == "rcdtp" else None
        result = evaluate(policy, replay, episodes=LIVE_EPISODES, seed=TEST_SEED, target_return=target,
                          progress=False)
        rows.append({"algorithm": algorithm, "rewards": label, "score": result.mean_score,
                     "score (D4RL's)": float(paper.d4rl_score(replay.dataset_id, [result.mean_return])[0]),
                     "score_sem": result.score_sem, "fit seconds": policy.fit_time_})
live = pd.DataFrame(rows)
print("one fit per cell; score: our scale, score (D4RL's): the same episodes on D4RL's scale")
live.pivot(index="algorithm", columns="rewards", values=["score", "score (D4RL's)"]).round(1)
"""),
md(r"""
`LIVE_EPISODES` episodes (10 in full mode, 2 in quick mode) and one fit per cell: read these as a
demonstration, and Section 3 for the result. Here a delayed score may even come out higher than the original;
10 episodes and one fit cannot show a change of the size Section 3 measures.

## 3 · Under the protocol: four hopper sets, three fits per cell, beside the paper

`dtp-course reproduce delayed-test --seeds 0 1 2` fits DTP-BC, RWDTP and RCDTP with the chosen settings on the
original and on the delayed rewards of each hopper set, on three datasets per cell (fit 0: the data as stored; fits
1-2: bootstrap resamples of the episodes), and plays each fit on the 50 episodes of the test block (the cell
prints the counts). `change %` is the delayed score against the original one, on each scale: the two differ,
since a scale's zero sits at its own random return. The paper's delayed scores are on D4RL's data and scale,
**quoted, not rerun**. The `original` cells are [lesson 02](02_mujoco_locomotion.ipynb)'s Table 1 hopper cells
again: the same settings, the same three data draws and the same test episodes give the same fits, so their
scores agree with that table.
"""),
code(r"""
grid = planned_rows("delayed-test", pd.read_csv(REPO_ROOT / "results" / "delayed_test.csv"))
summary = summarize_fits(grid, by=("dataset_id", "algorithm", "rewards"))
summary["kind"] = summary["dataset_id"].str.extract(r"hopper/([a-z-]+)-v1")[0]
wide = summary.pivot_table(index=["kind", "algorithm"], columns="rewards",
                           values=["score", "score_d4rl", "score_std_over_fits"])
table = pd.DataFrame({
    "original": wide[("score", "original")], "delayed": wide[("score", "delayed")],
    "sd over fits (original)": wide[("score_std_over_fits", "original")],
    "sd over fits (delayed)": wide[("score_std_over_fits", "delayed")],
    "original, D4RL scale": wide[("score_d4rl", "original")], "delayed, D4RL scale": wide[("score_d4rl", "delayed")]})
table["change %"] = 100 * (table["delayed"] - table["original"]) / table["original"].abs()
table["change %, D4RL scale"] = (100 * (table["delayed, D4RL scale"] - table["original, D4RL scale"])
                                 / table["original, D4RL scale"].abs())
table["paper, delayed (D4RL scale)"] = [paper.tree_score(paper.DELAYED.get(kind), algorithm)
                                        for kind, algorithm in table.index]
table = table.reindex([(k, a) for k in grids.KINDS for a in ("dtp-bc", "rwdtp", "rcdtp") if (k, a) in table.index])
print(f"test episodes per fit: {', '.join(map(str, grid['episodes'].unique()))}; fits per cell: "
      f"{', '.join(map(str, sorted(summary['fits'].unique())))}")
table.round(1)
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
fig, ax = plt.subplots(figsize=(9, 3.5))
kinds = [k for k in grids.KINDS if k in table.index.get_level_values(0)]
for i, algorithm in enumerate(("dtp-bc", "rwdtp", "rcdtp")):
    part = table.xs(algorithm, level="algorithm").reindex(kinds)
    ax.bar(np.arange(len(kinds)) + 0.27 * (i - 1), part["delayed"] - part["original"], width=0.27,
           yerr=np.hypot(part["sd over fits (original)"], part["sd over fits (delayed)"]), capsize=3,
           label=algorithm.upper())
ax.axhline(0, color="black", lw=0.8)
d4rl_per_point = paper.d4rl_points_per_point(replay.dataset_id, replay.ref_min_score, replay.ref_max_score)
right = ax.secondary_yaxis("right", functions=(lambda d: d * d4rl_per_point, lambda d: d / d4rl_per_point))
right.set_ylabel("delayed - original\n(score points, D4RL's scale)")   # a difference converts by one factor
ax.set(xticks=range(len(kinds)), xticklabels=kinds, xlabel="hopper dataset",
       ylabel=f"delayed - original\n(score points, our scale;\n1 point = {d4rl_per_point:.2f} on D4RL's)",
       title="Score change when all reward arrives at the episode's end\n(3 fits each; error bars: the two sds over fits, combined)")
ax.legend()
fig.tight_layout()
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
def line(algorithm):   # D4RL's scale, to read beside the paper's changes
    part = table.xs(algorithm, level="algorithm")
    return ", ".join(f"{kind} {row['original, D4RL scale']:.1f} → {row['delayed, D4RL scale']:.1f} "
                     f"({row['change %, D4RL scale']:+.0f}%)" for kind, row in part.iterrows())

def paper_change(algorithm):
    # The paper's own change on D4RL's hopper sets (quoted, not rerun): Table 1 against its delayed-reward table.
    changes = []
    for kind in grids.KINDS:
        before = paper.tree_score(paper.TABLE1.get(("hopper", kind)), algorithm)
        after = paper.tree_score(paper.DELAYED.get(kind), algorithm)
        changes.append(f"{kind} {100 * (after - before) / before:+.0f}%")
    return ", ".join(changes)

display(Markdown("\n".join([
    "Ours, D4RL's scale, original → delayed:",
    "",
    f"- **DTP-BC** (ignores rewards): {line('dtp-bc')}.",
    f"- **RWDTP**: {line('rwdtp')}.",
    f"- **RCDTP**: {line('rcdtp')}.",
    "",
    f"The paper's changes on D4RL's hopper data (quoted, not rerun): RWDTP {paper_change('rwdtp')}; "
    f"RCDTP {paper_change('rcdtp')}. Compare each of our changes with the spread over fits in the table before "
    "calling it a drop.",
])))
"""),
md(r"""
## Takeaways
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
cells = summary.set_index(["kind", "algorithm", "rewards"])


def costs(algorithm):
    # the sets where the delayed score is below the original by more than two standard errors of the difference
    return [k for k in kinds if beyond_noise(cells.loc[(k, algorithm, "original")], cells.loc[(k, algorithm, "delayed")])]


def mean_change(algorithm):
    return table.xs(algorithm, level="algorithm")["change %, D4RL scale"].mean()


display(Markdown(
    "- Delaying rewards keeps *which* episodes were good and removes *when*. DTP-BC ignores rewards: the same "
    "data, weights all 1 and the same fit seed and resample give the same trees, so its two columns must be equal, "
    "a check on the pipeline.\n"
    "- RWDTP with $\\gamma = 1$ gives every step its episode's weight after delaying; it loses the ranking of "
    f"steps within an episode (by reward still ahead). Beyond the noise that cost it score on **{len(costs('rwdtp'))} "
    f"of {len(kinds)}** sets" + (f" ({', '.join(costs('rwdtp'))})" if costs("rwdtp") else "") + " (Section 3).\n"
    "- RCDTP's return-to-go becomes an episode label, and at run time it counts down by rewards it was never "
    f"trained to count down by. Beyond the noise that cost it score on **{len(costs('rcdtp'))} of {len(kinds)}** "
    "sets" + (f" ({', '.join(costs('rcdtp'))})" if costs("rcdtp") else "") + ".\n"
    f"- The paper's claim, RWDTP robust to delayed rewards and RCDTP not (its changes: RWDTP {paper_change('rwdtp')}; "
    f"RCDTP {paper_change('rcdtp')}): on our data "
    + ("it holds" if not costs("rwdtp") and costs("rcdtp") else
       "RWDTP is not robust either" if costs("rwdtp") and costs("rcdtp") else
       "RCDTP is not hurt either" if not costs("rcdtp") and not costs("rwdtp") else
       "it turns round: RWDTP loses and RCDTP does not")
    + f", with RWDTP below its original beyond the noise on {len(costs('rwdtp'))} of {len(kinds)} sets and RCDTP on "
    f"{len(costs('rcdtp'))}; mean change on D4RL's scale RWDTP {mean_change('rwdtp'):+.0f}%, RCDTP "
    f"{mean_change('rcdtp'):+.0f}% (each set's, beside the paper's, in Section 3's list).\n"
    "- \"Beyond the noise\": the drop exceeds two standard errors of the difference of the two means over 3 fits."))
"""),
md(r"""

## Exercises

### Exercise 1 · The weight after delaying

Write `episode_weights(data, start, stop, p, low, high)`: RWDTP's weights ($\gamma = 1$, power `p`) of the
steps `start:stop` of one episode of `data`, $w_t = \big((R_t - R_\text{low}) / (R_\text{high} - R_\text{low})\big)^p$,
with $R_t$ computed from that episode's rewards alone (a loop or `np.cumsum`, not the package) and the
dataset's lowest and highest return `low` and `high` given. The check compares it with the package on several episodes of `replay` and
of `delayed`, then prints how many distinct weights one episode holds before and after delaying.

**Think first:** how many distinct weights should an episode of `delayed` hold?
"""),
code(r"""
def check_distinct(episode_weights):
    assert episode_weights is not None, "write episode_weights(data, start, stop, p, low, high) first"
    starts = np.flatnonzero(replay.episode_starts)
    stops = np.append(starts[1:], len(replay.rewards))
    for data in (replay, delayed):
        returns = discounted_returns(data.rewards, data.episode_starts, gamma=1.0)
        low, high = returns.min(), returns.max()
        for i in (0, episode, len(starts) - 1):
            ours = np.asarray(episode_weights(data, starts[i], stops[i], p, low, high))
            package = return_weights(returns, p=p)[starts[i]:stops[i]]
            assert ours.shape == package.shape, f"one weight per step of the episode ({stops[i] - starts[i]})"
            assert np.allclose(ours, package), \
                f"episode {i}: R_t = sum of the rewards from t to the episode's end, then ((R_t - low) / (high - low)) ** p"
    bounds = {id(d): (lambda r: (r.min(), r.max()))(discounted_returns(d.rewards, d.episode_starts, gamma=1.0))
              for d in (replay, delayed)}
    before, after = (len(np.unique(np.round(episode_weights(d, first, end, p, *bounds[id(d)]), 12)))
                     for d in (replay, delayed))
    print(f"correct: the episode of Section 1 ({end - first} steps) holds {before} distinct weights, "
          f"{after} after delaying")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
episode_weights = None  # your function
check_distinct(episode_weights)
"""),
code(r"""
# Worked solution
def episode_weights(data, start, stop, p, low, high):
    rewards = data.rewards[start:stop]
    returns = np.cumsum(rewards[::-1])[::-1]           # R_t: the rewards from t to the episode's end
    return ((returns - low) / (high - low)) ** p


check_distinct(episode_weights)
""", hidden=True),
md(r"""
### Exercise 2 · Hold the target

Trained on delayed rewards, RCDTP saw a return-to-go that stays at $G$ all episode. Write a wrapper
`HoldTarget(policy)` that forwards `reset` and `act` to a fitted RCDTP but in `observe` advances only the
timestep (pass zero rewards to the wrapped policy's `observe`), so the target stays where it started, as in
training. The check fits a tiny RCDTP (5 trees), calls `act` and `observe` three times, and looks at the target
and the timestep.
"""),
code(r"""
def check_hold(wrapper_class):
    assert wrapper_class is not None, "define HoldTarget first"
    base = RCDTP(**{**{k: v for k, v in SETTINGS["rcdtp"].items() if k != "target"}, "n_estimators": 5},
                 seed=0, verbose=False).fit(delayed)
    held = wrapper_class(base)
    held.reset(123.0)
    observation = replay.observations[:1]
    for _ in range(3):
        held.act(observation)
        held.observe(np.array([10.0]))
    assert np.allclose(base.target_return, 123.0), "the target must not move"
    assert np.all(base.timestep == 3), "the timestep must advance"
    print("correct: target held at 123, timestep 3")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
HoldTarget = None  # your code: class HoldTarget: ...
check_hold(HoldTarget)
"""),
code(r"""
# Worked solution
class HoldTarget:
    # A fitted RCDTP whose target does not count down: rewards only advance the timestep.
    def __init__(self, policy):
        self.policy = policy

    def __getattr__(self, name):                 # max_return_, reference scores, check_env, ...
        return getattr(self.policy, name)

    def reset(self, target_return=None):
        self.policy.reset(target_return)
        return self

    def act(self, observation):
        return self.policy.act(observation)

    def observe(self, reward):
        self.policy.observe(np.zeros_like(np.asarray(reward, dtype=float)))

check_hold(HoldTarget)
""", hidden=True),
md(r"""
Try it: evaluate `HoldTarget(policy)` for the RCDTP fitted on `delayed` in Section 2 (the last `policy` and
`target` of Section 2's loop) and compare with the plain policy (question 3).

## Questions
1. With all reward on the last step, what does RWDTP's weight of a sample become with $\gamma = 1$, and with
   $\gamma < 1$?
2. Why is DTP-BC unaffected by delaying the rewards?
3. What does RCDTP's return-to-go input become when rewards are delayed, and would holding the target at run
   time (Exercise 2) help? Why or why not?
4. Why does this experiment need three fits per cell before a drop can be called a drop?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
print(f"this run: {(time.perf_counter() - lesson_start) / 60:.1f} minutes")
"""),
md(r"""
**Next:** [09 · The return power p](09_return_power_p.ipynb).
"""),
]
write(sys.argv[1] if len(sys.argv) > 1 else str(Path(__file__).resolve().parents[2] / "notebooks") + "/" + "08_delayed_rewards.ipynb", cells)
