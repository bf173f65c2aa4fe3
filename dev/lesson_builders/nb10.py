import sys; from pathlib import Path; sys.path.insert(0, str(Path(__file__).resolve().parent))
from nbbuild import md, code, write

cells = [
md(r"""
# 10 · Speed: fitting and acting, trees against neural offline RL

**You need:** [02 · MuJoCo locomotion](02_mujoco_locomotion.ipynb) (the hopper data and the two policies).
**Run time:** about 1½ minutes in full mode on a 2-core CPU (two fits on hopper's medium-replay set, three small
ones in Exercise 3, and timing loops; the table of Section 4 is read from `results/speed.csv`); quick mode about
a minute. The
last cell prints this run's. **Next:** [11 · Explainability](11_explainability.ipynb). Terms:
[glossary](glossary.md). Scores and their ±: [how to read our numbers](reading_our_numbers.md).

**What you will learn**
- why one action at a time is the case that matters in control, and why XGBoost's own `predict` is slow at it;
- how the course's fast path walks the fitted trees as flat arrays, and a check that it returns the same actions;
- how long evaluation takes against the simulator alone, and where the time goes;
- fit time, time per action and test score of RWDTP and RCDTP against d3rlpy's BC, CQL, IQL and Decision
  Transformer on the 1M-step hopper expert set, each baseline trained until its validation score stopped
  improving or 20 minutes ran out.

Timings depend on the machine and on what else runs on it: every table prints the machine and its load average,
and every comparison below is between numbers measured in the same run.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
import time

from dtp_course.config import quick_mode

lesson_start = time.perf_counter()
print("mode:", "quick (DTP_QUICK=1: small datasets)" if quick_mode() else "full")
"""),
md(r"""
## Setup

The live part of the lesson uses hopper's SAC-made medium-replay set (`dtp/hopper/medium-replay-v1`), the smallest
of the hopper sets; the cell prints how long each fit took. The settings are the locomotion grids' (printed below).
"""),
code(r"""
import re

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from IPython.display import Markdown, display

from dtp_course import RCDTP, RWDTP, load_dataset, plots, speed
from dtp_course.config import REPO_ROOT
from dtp_course.experiments import paper
from dtp_course.experiments.settings import LOCOMOTION
from dtp_course.policies import rcdtp_features

SETTINGS = {"rwdtp": LOCOMOTION.tree("rwdtp"), "rcdtp": LOCOMOTION.tree("rcdtp")}
for name, settings in SETTINGS.items():
    print(f"{name.upper()}: {settings}")


def make_policy(algorithm, **overrides):
    # RWDTP or RCDTP with the locomotion settings, changed by `overrides` (for example n_estimators=10).
    Policy = RCDTP if algorithm == "rcdtp" else RWDTP
    return Policy(**{**SETTINGS[algorithm], **overrides}, seed=0, verbose=False)


data = load_dataset("dtp/hopper/medium-replay-v1")
rwdtp = make_policy("rwdtp").fit(data)
rcdtp = make_policy("rcdtp").fit(data)
print(f"RWDTP fit {rwdtp.fit_time_:.1f} s, RCDTP fit {rcdtp.fit_time_:.1f} s on {len(data):,} steps;",
      speed.machine())
"""),
md(r"""
## 1 · One action at a time

In an episode the policy gets one observation and must answer before the simulator (or the robot) can move on.
Both policies are boosted trees: the action is a base value plus the sum of the $K$ trees' leaves,

$$a(s) = b + \sum_{k=1}^{K} f_k(s), \qquad f_k(s) = \text{the value of the leaf that } s \text{ falls in, in tree } k,$$

clipped to the action bounds (RCDTP's input is $(s, \hat R_t, t)$ instead of $s$). The sum itself is cheap. But
the fitted `XGBRegressor.predict` pays a fixed cost per call (building a prediction context, checking its
input) whatever the model. The policies' `act` walks the trees itself in compiled code (`dtp_course.fast_trees`).

**Think first:** for a single observation, how many times faster than `predict` do you expect the walk to be:
2x, 10x or 100x?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
observation = data.observations[0]
rows = []
for name, policy, row in (("RWDTP", rwdtp, observation[None]),
                          ("RCDTP", rcdtp, rcdtp_features(observation[None], [rcdtp.max_return_], [0]))):
    predict = speed.per_call_seconds(lambda: policy.model_.predict(row), repeats=200)
    act = speed.per_action_seconds(policy, observation, repeats=2000)
    rows.append({"policy": name, "trees": policy.flat_trees_.roots.size, "depth": policy.flat_trees_.depth,
                 "XGBRegressor.predict (us)": 1e6 * predict, "act (us)": 1e6 * act, "speed-up": predict / act})
timing = pd.DataFrame(rows).set_index("policy")
print(speed.machine())
timing.round(1)
"""),
md(r"""
The `trees` column counts one tree per action dimension per boosting round (hopper has 3 action dimensions). Same
actions? The fast path must be an implementation detail, not an approximation:
"""),
code(r"""
# NBVAL_CHECK_OUTPUT
states = data.observations[:2000]
slow = np.clip(rwdtp.model_.predict(states), -1, 1)
fast = np.stack([rwdtp.act(s) for s in states[:200]])
print("RWDTP act == XGBoost predict on 200 states:", np.allclose(fast, slow[:200], atol=1e-5))
print("RWDTP batch fast path == XGBoost predict on 2000 states:",
      np.allclose(rwdtp.flat_trees_.predict(states).clip(-1, 1), slow, atol=1e-5))
"""),
md(r"""
## 2 · How the fast path works

`FlatTrees` lays every node of every tree in one table, a row per node: the feature it splits on, the row of its
left child (the right child is the row after the left child, XGBoost's layout) and the threshold. A leaf points to itself with
threshold $+\infty$, so a walk can always take exactly $D$ steps (the depth). Here is the walk in plain Python for
one observation; the compiled version does the same, 16 trees side by side so that their memory reads overlap.
"""),
code(r"""
flat = rwdtp.flat_trees_
feature, left = flat.nodes[:, 0], flat.nodes[:, 1]
threshold = flat.nodes.view(np.float32)[:, 2]

def margin_in_python(x):
    total = flat.base_margin.astype(np.float64).copy()
    for root in flat.roots:                      # one tree after another
        node = root
        for _ in range(flat.depth):              # a leaf points to itself, so extra steps stay put
            node = left[node] + (x[feature[node]] >= threshold[node])
        total += flat.value[node]                # the leaf's contribution (zeros except its action dim)
    return total

print(pd.DataFrame({"feature": feature[:5], "left child": left[:5], "threshold": threshold[:5]}))
x = observation.astype(np.float32)
print("plain Python == compiled:", np.allclose(margin_in_python(x), flat.margin(x[None])[0], atol=1e-4))
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
python_us = 1e6 * speed.per_call_seconds(lambda: margin_in_python(x), repeats=5)
compiled_us = 1e6 * speed.per_call_seconds(lambda: flat.margin(x[None]), repeats=2000)
display(Markdown(f"{len(flat.nodes):,} nodes in {flat.roots.size} trees: the plain-Python walk takes "
                 f"**{python_us:,.0f} us**, the compiled one **{compiled_us:.1f} us** "
                 f"({python_us / compiled_us:,.0f}x), for the same {flat.roots.size} x {flat.depth} steps."))
"""),
md(r"""
## 3 · Evaluation against the simulator alone

`evaluate` runs the episodes side by side in a vector env with one batched `act` per step. To see what the policy
adds, `speed.evaluation_overhead` records the actions of 10 evaluation episodes and replays them in a fresh vector
env with the same seed: the simulator alone, the same steps. A ratio of 1.0 would mean the policy costs nothing.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
overhead = pd.DataFrame({name: speed.evaluation_overhead(policy, data, episodes=10)
                         for name, policy in (("RWDTP", rwdtp), ("RCDTP", rcdtp))}).T
print(speed.machine())
overhead.round(2)
"""),
md(r"""
## 4 · Trees against neural offline RL on hopper expert

`python benchmarks/speed.py` fits every method on the 1M-step hopper expert set (`dtp/hopper/expert-v1`) in one run
on one machine and adds its rows to `results/speed.csv`; the table reads the latest run. Each neural baseline
(d3rlpy 2.8, CPU) is scored on 5 episodes of the validation block at a fixed interval of gradient steps; it
trains until 5 scores in a row bring no gain, or until its cap of gradient steps or of training seconds runs
out, and keeps its best validated parameters. The `budget` column gives the caps and the interval, `stopped`
says which ended the run, and the cell after the table spells both out. Every score is then measured on 50
test-block episodes, on our scale and on D4RL's. The `fits` column counts the data each method was fitted on
(fit 0: the set as stored; fit k > 0: bootstrap resample k of its episodes): the table gives means over the
fits, with the standard deviation over fits where there are several; `se` is the standard error of the mean
(sd over fits / √fits, or, with one fit, the standard error over its episodes).

**Think first:** the table's first two rows say how long the trees took to fit. What would you expect a network
to reach in its budget?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
results = pd.read_csv(REPO_ROOT / "results" / "speed.csv")
results = results[results["dataset_id"] == "dtp/hopper/expert-v1"]
latest_run, latest = speed.summarize_run(results)    # the latest run; means over its fits, one row per method
print(f"run {latest_run}: {int(latest['fits'].sum())} rows (methods x fits)")
print("means over the fits; se: of the mean (sd over fits / sqrt(fits), or one fit's se over its episodes)")
latest[["fits", "budget", "stopped", "gradient_steps", "fit_seconds", "act_us", "predict_one_row_us",
        "evaluate_over_simulator", "score", "score sd over fits", "score se", "score_d4rl", "score_d4rl sd over fits",
        "score_d4rl se", "fit / RWDTP", "act / RWDTP", "machine"]].round(2)
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
def budget_words(text):
    # "1000000 steps or 1200 s, patience 5 x 2000 steps" -> plain words; other text is returned as it is
    found = re.fullmatch(r"(\d+) steps or (\d+) s, patience (\d+) x (\d+) steps", str(text))
    if not found:
        return str(text)
    steps, seconds, patience, every = map(int, found.groups())
    return (f"at most {steps:,} gradient steps or {seconds / 60:.0f} minutes of training, scored every {every:,} "
            f"steps, stopped after {patience} scores without gain")


nets = latest.drop(index=["rwdtp", "rcdtp"], errors="ignore")
lines = [f"- **{name.upper()}**: {budget_words(row['budget'])}; it trained **{row['gradient_steps']:,.0f}** "
         f"gradient steps{' (mean over its fits)' if row['fits'] > 1 else ''} in {row['fit_seconds']:.0f} s"
         f"{' on average' if row['fits'] > 1 else ''}; what stopped it: {row['stopped']}."
         for name, row in nets.iterrows()]
display(Markdown("The networks' budgets in this run (the seconds count training only: the validation episodes' "
                 "time is not charged to the budget):\n\n" + "\n".join(lines)
                 + f"\n\nFor scale, IQL's authors train it for {paper.IQL_GRADIENT_STEPS:,} gradient steps on "
                 f"these tasks, the Decision Transformer's for {paper.DT_GRADIENT_STEPS:,}."))
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
fig, axes = plt.subplots(1, 3, figsize=(15, 3.8))
names = [name.upper() for name in latest.index]
low, high = latest["fits"].min(), latest["fits"].max()
fits_text = "one fit" if high == 1 else f"mean of {low} fits" if low == high else f"mean of {low}-{high} fits"
axes[0].bar(names, latest["fit_seconds"], color="tab:blue")
axes[0].set(yscale="log", ylabel="fit time (s, log scale)", title="Fit time (networks: until they stopped)")
axes[1].bar(names, latest["act_us"], color="tab:orange")
axes[1].set(yscale="log", ylabel="per action (us, log scale)", title="One action for one observation")
axes[2].bar(names, latest["score_d4rl"], yerr=latest["score_d4rl se"], color="tab:green", capsize=3)
axes[2].set(ylabel="normalized score, D4RL's scale",
            title=f"Test score ({fits_text}, 50 episodes each;\nerror bars: standard error of the mean)")
data_refs = pd.read_csv(REPO_ROOT / "results" / "locomotion_datasets.csv").set_index("dataset_id").loc["dtp/hopper/expert-v1"]
plots.second_scale(axes[2], "dtp/hopper/expert-v1", data_refs["ref_min_score"], data_refs["ref_max_score"], left="d4rl")
for ax in axes:
    ax.tick_params(axis="x", rotation=30)
fig.suptitle(f"hopper expert-v1, one run on one machine ({latest['machine'].iloc[0]} at the first row)")
fig.tight_layout()
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
trees, networks = latest.loc[["rwdtp", "rcdtp"]], latest.drop(index=["rwdtp", "rcdtp"])
fastest_net, best_net = networks["act_us"].idxmin(), networks["score_d4rl"].idxmax()


def times(a, b):
    # "3.2x faster than" or "1.5x slower than": how a's time per action compares with b's.
    ratio = b / a
    return f"{ratio:.1f}x faster than" if ratio >= 1 else f"{1 / ratio:.1f}x slower than"


display(Markdown(
    f"In the benchmark run (`results/speed.csv`) RWDTP fitted in **{trees.loc['rwdtp', 'fit_seconds']:.0f} s** and RCDTP in "
    f"**{trees.loc['rcdtp', 'fit_seconds']:.0f} s**; the networks trained for "
    f"{networks['fit_seconds'].min():.0f}-{networks['fit_seconds'].max():.0f} s. Per action RWDTP took "
    f"**{trees.loc['rwdtp', 'act_us']:.0f} us** and RCDTP **{trees.loc['rcdtp', 'act_us']:.0f} us**: RWDTP "
    f"{times(trees.loc['rwdtp', 'act_us'], networks.loc[fastest_net, 'act_us'])} the fastest network "
    f"({fastest_net.upper()}, {networks.loc[fastest_net, 'act_us']:.0f} us)"
    + (f" and {times(trees.loc['rwdtp', 'act_us'], networks.loc['dt', 'act_us'])} the Decision Transformer"
       if "dt" in networks.index else "")
    + f". On D4RL's scale the trees scored {trees.loc['rwdtp', 'score_d4rl']:.1f} / "
    f"{trees.loc['rcdtp', 'score_d4rl']:.1f} (RWDTP / RCDTP) and the best network, {best_net.upper()}, "
    f"{networks.loc[best_net, 'score_d4rl']:.1f}."))
"""),
md(r"""
For context, the paper's figures on hopper-expert (their machine: a 24-core i9 for the trees, an RTX 4090 for the
transformers), **quoted, not measured here**: training RWDTP 9.64 s, RCDTP 11.36 s, DT 2896.67 s, Trajectory
Transformer 1961.87 s; inference per action RWDTP 315 us, RCDTP 257 us, DT 23,000 us; normalized return
RWDTP 111.81, RCDTP 113.68, DT 116.25, Trajectory Transformer 110.82 on D4RL's scale.

## Takeaways
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
best_tree = trees["score"].idxmax()
ahead = [n for n in networks.index
         if networks.loc[n, "score"] - trees.loc[best_tree, "score"]
         > 2 * np.hypot(networks.loc[n, "score se"], trees.loc[best_tree, "score se"])]
score_line = (f"- On score (our scale, 50 test episodes each), {' and '.join(n.upper() for n in ahead)} beat the better "
              f"tree ({best_tree.upper()}) by more than two standard errors of the difference; "
              + "; ".join(f"{n.upper()} stopped on: {networks.loc[n, 'stopped']}" for n in ahead)
              + ". A fit that stopped on a plateau got what more training would not have bought."
              if ahead else
              f"- On score (our scale, 50 test episodes each), no network beat the better tree ({best_tree.upper()}) "
              "by more than two standard errors of the difference.")
capped = [n for n in networks.index if networks.loc[n, "fits out of time"] > 0]   # hit the time cap in a fit
capped_text = ", ".join(f"{n.upper()} in {networks.loc[n, 'fits out of time']:.0f} of {networks.loc[n, 'fits']:.0f} "
                        f"fits ({networks.loc[n, 'gradient_steps']:,.0f} gradient steps on average)" for n in capped)
capped_line = [f"- The time cap ended training before a plateau for {capped_text}: those scores say what this "
               "budget buys on this CPU, not what the method reaches with full training."] if capped else []
display(Markdown("\n".join([
    f"- Per action, XGBoost's `predict` pays a fixed cost per call; walking the same trees as flat arrays in "
    f"compiled code gives the same actions faster: in Section 1, RWDTP {timing.loc['RWDTP', 'XGBRegressor.predict (us)']:,.0f} us "
    f"-> {timing.loc['RWDTP', 'act (us)']:.0f} us ({timing.loc['RWDTP', 'speed-up']:.0f}x) and RCDTP "
    f"{timing.loc['RCDTP', 'XGBRegressor.predict (us)']:,.0f} us -> {timing.loc['RCDTP', 'act (us)']:.0f} us "
    f"({timing.loc['RCDTP', 'speed-up']:.0f}x). Section 3 shows what that leaves of an evaluation's time to the "
    f"simulator.",
    f"- The walk is probably limited by memory reads rather than arithmetic (this RWDTP has {len(flat.nodes):,} "
    f"nodes, more than a CPU's fast caches hold), which is why 16 trees are walked side by side: a hypothesis this "
    f"lesson does not test.",
    f"- Evaluation cost {overhead.loc['RWDTP', 'ratio']:.2f}x the simulator alone for RWDTP and "
    f"{overhead.loc['RCDTP', 'ratio']:.2f}x for RCDTP (Section 3): the policy's share of an evaluation's time, on "
    f"this machine as it was loaded during the run.",
    f"- On hopper expert (Section 4) the trees fitted in {trees['fit_seconds'].max() / 60:.1f} minutes or less "
    f"without a GPU; per action RWDTP was {'faster' if trees.loc['rwdtp', 'act_us'] < networks['act_us'].min() else 'not faster'} "
    f"than every network, and RCDTP was {'faster' if trees.loc['rcdtp', 'act_us'] < networks['act_us'].min() else 'not faster'} "
    f"than every network too.",
    score_line,
] + capped_line)))
"""),
md(r"""
## Exercises

### Exercise 1 · Speed-up, from the table

Write `speedup(table, policy)`: how many times faster `policy`'s `act` is than its `XGBRegressor.predict`, from
the two time columns of a table shaped like Section 1's `timing` (`"act (us)"`, `"XGBRegressor.predict (us)"`).
The check tries it on `timing` and on a table of made-up times without the `speed-up` column.
"""),
code(r"""
def check_speedup(speedup):
    assert speedup is not None, "write speedup(table, policy) first"
    made_up = pd.DataFrame({"act (us)": [2.0, 40.0], "XGBRegressor.predict (us)": [30.0, 10.0]}, index=["A", "B"])
    for table in (timing, made_up):
        for policy in table.index:
            expected = table.loc[policy, "XGBRegressor.predict (us)"] / table.loc[policy, "act (us)"]
            assert np.isclose(speedup(table, policy), expected, rtol=1e-3), \
                f"{policy}: predict time divided by act time (a value below 1 means act is slower)"
    print(f"correct: RCDTP's act is {speedup(timing, 'RCDTP'):.1f}x faster than its predict")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
speedup = None  # your function
check_speedup(speedup)
"""),
code(r"""
# Worked solution
def speedup(table, policy):
    return table.loc[policy, "XGBRegressor.predict (us)"] / table.loc[policy, "act (us)"]


check_speedup(speedup)
""", hidden=True),
md(r"""
### Exercise 2 · How many steps does one action take?

The walk of Section 2 always takes exactly `depth` steps in every tree. Write `steps_per_action(flat)`, the
number of node visits the walk makes for one observation, from `flat.roots` and `flat.depth`.
"""),
code(r"""
def check_steps(function):
    assert function is not None, "define steps_per_action first"
    for policy in (rwdtp, rcdtp):
        expected = policy.flat_trees_.roots.size * policy.flat_trees_.depth
        assert function(policy.flat_trees_) == expected, "one visit per level per tree"
    print(f"correct: RWDTP {function(rwdtp.flat_trees_):,} visits, RCDTP {function(rcdtp.flat_trees_):,}")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
steps_per_action = None  # your code: def steps_per_action(flat): ...
check_steps(steps_per_action)
"""),
code(r"""
# Worked solution
def steps_per_action(flat):
    return flat.roots.size * flat.depth

check_steps(steps_per_action)
""", hidden=True),
md(r"""
### Exercise 3 · Time against the number of trees

Fit RWDTP with $K$ = 10, 50 and 150 boosting rounds (`make_policy("rwdtp", n_estimators=k)`) and time `act`
with `speed.per_action_seconds(policy, observation, repeats=2000)`. Return a DataFrame with columns `K`, `nodes`
and `act (us)`. **Think first:** past a fixed cost per call, how should the time grow with $K$?
"""),
code(r"""
def check_k_table(table):
    assert table is not None, "return the DataFrame"
    assert list(table["K"]) == [10, 50, 150], "one row per K, in order"
    assert (table["nodes"].diff().iloc[1:] > 0).all(), "more trees, more nodes"
    # boosting adds trees to the same ensemble: K = 100 (Section 2's RWDTP) lies between K = 50 and K = 150
    assert table["nodes"].iloc[1] < len(flat.nodes) < table["nodes"].iloc[2], \
        "nodes: the number of nodes of the flattened trees (as len(flat.nodes) for Section 2's K = 100)"
    assert table["act (us)"].iloc[-1] > table["act (us)"].iloc[0], "150 trees cost more than 10"
    print("correct:")
    display(table.round(1))
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
your_k_table = None  # your code
check_k_table(your_k_table)
"""),
code(r"""
# Worked solution
def act_time_vs_trees(dataset, ks):
    rows = []
    for k in ks:
        policy = make_policy("rwdtp", n_estimators=k).fit(dataset)
        seconds = speed.per_action_seconds(policy, dataset.observations[0], repeats=2000)
        rows.append({"K": k, "nodes": len(policy.flat_trees_.nodes), "act (us)": 1e6 * seconds})
    return pd.DataFrame(rows)

check_k_table(act_time_vs_trees(data, [10, 50, 150]))
""", hidden=True),
md(r"""
What to look for in your table: a fixed cost per call (checking the observation, clipping the action), then a
time that grows with the number of trees, since each tree is one walk of `depth` memory reads. Is the growth
linear in $K$? On a busy machine one timing can hide the trend (another process takes the core for a moment): if
your table is not monotone, time each policy again and keep the fastest of a few runs, the least disturbed.

## Questions
1. Why is one action at a time the case that matters in control?
2. Why is XGBoost's own `predict` slow for one row, and what does walking the trees as flat arrays save?
3. How does the time per action grow with the number of trees $K$ and their depth $D$?
4. Section 4's networks stopped for different reasons. Which of their scores would you expect to move with a
   longer budget, and how would you check?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
print(f"this run: {(time.perf_counter() - lesson_start) / 60:.1f} minutes")
"""),
md(r"""
**Next:** [11 · Explainability](11_explainability.ipynb).
"""),
]
write(sys.argv[1] if len(sys.argv) > 1 else str(Path(__file__).resolve().parents[2] / "notebooks") + "/" + "10_speed.ipynb", cells)
