import sys; from pathlib import Path; sys.path.insert(0, str(Path(__file__).resolve().parent))
from nbbuild import md, code, write

cells = [
md(r"""
# 00 · Start here: offline reinforcement learning in one lesson

**You need:** Python and a little numpy; no reinforcement learning yet. **Run time:** under a minute, full or quick mode, on a
2-core CPU; the last cell prints this run's. **Next:** [01 · CartPole and Pendulum](01_cartpole_pendulum.ipynb). Terms: [glossary](glossary.md).

**What you will learn**
- what *offline* reinforcement learning is, and why it is harder than copying the data;
- *distribution shift*, and why plain behaviour cloning copies the data's average behaviour;
- the two ideas this course is built on: **weighting** actions by their return (RWR, AWR, and the return-weighted
  tree policy RWDTP) and **conditioning** on the return still wanted (RvS, Decision Transformer, and the
  return-conditioned tree policy RCDTP);
- the map of the course, and how to run it.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
import time

from dtp_course.config import quick_mode

lesson_start = time.perf_counter()
print("mode:", "quick (DTP_QUICK=1: small datasets)" if quick_mode() else "full")
"""),
md(r"""
## Section 1 · The problem

An agent acts in an environment: in state $s_t$ it takes action $a_t$, receives reward $r_t$ and moves to
$s_{t+1}$. The **return** from step $t$ of an episode that ends at step $T$ is

$$R_t = \sum_{k=t}^{T} \gamma^{\,k-t}\, r_k, \qquad 0 < \gamma \le 1 .$$

*Online* RL learns a policy $\pi(a \mid s)$ by trying actions and seeing what happens. **Offline** RL gets a
fixed dataset $\mathcal{D} = \{(s_n, a_n, r_n)\}$ recorded earlier by some *behaviour* policy (a person, a
controller, an older agent) and must return a policy **without ever interacting** with the environment while
learning. That is the situation of a hospital with treatment records, a robot with logs of its past runs, or a
car maker with recorded drives: trying things out is costly or dangerous, the data are already there.
"""),
md(r"""
## Section 2 · Distribution shift, and why copying is not enough

The simplest offline method is **behaviour cloning** (BC): fit $\pi$ to reproduce the dataset's actions,

$$\min_\pi \sum_n \lVert a_n - \pi(s_n) \rVert^2 .$$

Two things go wrong.
1. **It copies everything.** If the data mix good and bad behaviour, BC learns their average.
2. **Distribution shift.** A learned policy makes small mistakes; each one takes it to states slightly unlike
   those in the data, where its next mistake is larger. Errors *compound* over an episode. Methods that try to
   do better than the data (by estimating values of actions the data never took) meet the same problem harder:
   they can believe in actions nobody ever tried.

The tree policies of this course stay inside the data (they only ever imitate actions that were taken) and
improve on plain copying by choosing **which** actions to imitate.
"""),
md(r"""
## Section 3 · Weighting and conditioning

**Weighting.** Reward-weighted regression (RWR, Peters & Schaal 2007) and advantage-weighted regression (AWR,
Peng et al. 2019) imitate every action, but weigh each by how well things went after it. The **return-weighted
decision tree policy** (RWDTP) does this with a min-max scaled return and a power $p$:

$$J(\pi) = \sum_n w_n \,\lVert a_n - \pi(s_n) \rVert^2, \qquad
w_n = \tilde R_n^{\,p}, \qquad \tilde R_n = \frac{R_n - \min R}{\max R - \min R}.$$

With $p = 0$ every weight is 1: plain behaviour cloning (we call it DTP-BC). Larger $p$ leans on the best steps.

**Conditioning.** Return-conditioned supervised learning (RvS, Emmons et al. 2022) and the Decision Transformer
(Chen et al. 2021) give the policy the *return still to come* as an input, $a = \pi(s, \mathrm{RTG}, t)$ with
$\mathrm{RTG}_t = \sum_{k \ge t} r_k$, learned by plain regression on the data. At run time you ask for a high
return and the policy acts as the data acted when such a return followed. The **return-conditioned decision tree
policy** (RCDTP) is that, with trees; after each step its target is updated,
$\mathrm{target}_{t+1} = \mathrm{target}_t - r_t$.

Both fit gradient-boosted trees with XGBoost (Koirala & Fleming, CoRL 2024) on a CPU, with no gradient steps
to tune: a fit takes a second or two on this lesson's small data (Section 4 prints it) and much longer with 1,000
trees on the million-step locomotion sets; every grid's CSV in `results/` records each fit's seconds.
"""),
md(r"""
## Section 4 · See it once

Setup: the course's helper package, `dtp_course`, makes its datasets locally on first use (a progress bar shows
it), so nothing is downloaded.
"""),
code(r"""
import matplotlib.pyplot as plt
import numpy as np
from IPython.display import Markdown, display

from dtp_course import RWDTP, evaluate, load_dataset
from dtp_course.returns import discounted_returns, return_weights
"""),
md(r"""
The CartPole data come from a controller that balances the pole for the full 500 steps, made *medium* by
random pushes that often make the pole fall long before 500 steps. Look at the returns first.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
data = load_dataset("dtp/cartpole/medium-v0")
returns = data.episode_returns()
fig, ax = plt.subplots(figsize=(6, 3))
ax.hist(returns, bins=25)
ax.set(xlabel="episode return (steps the pole stayed up)", ylabel="episodes", title=data.dataset_id)
plt.show()
print(data)
"""),
md(r"""
Each policy is then played for 10 fresh episodes (env seeds 0-9; the data were recorded on other seeds).

**Think first:** behaviour cloning copies the data's average behaviour. Will it balance longer or shorter than
the data's typical episode? And the return-weighted policy with $p = 1$?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
settings = dict(gamma=1.0, n_estimators=100, max_depth=11, verbose=False)   # the paper's K = 100, D = 11
print("settings of both fits:", settings)
scores = {}
for name, p in (("behaviour cloning (p = 0)", 0.0), ("RWDTP (p = 1)", 1.0)):
    policy = RWDTP(p=p, **settings).fit(data)
    result = evaluate(policy, data, episodes=10, seed=0, progress=False)
    scores[name] = (result.mean_return, policy.fit_time_)
    print(f"{name:28s} return {result.mean_return:6.1f} over 10 episodes, fit {policy.fit_time_:.2f} s")
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
(bc, bc_fit), (rw, rw_fit) = scores.values()
verdict = ("Both balance about as long. The pushes were random, left as often as right, so in each state the most "
           "common action is still the controller's, and copying the average recovers the expert: averaging "
           "hurts when the bad behaviour is *systematic*. Lesson 09 compares p = 0 with larger p on such data "
           "(a medium and an expert walker mixed)."
           if abs(bc - rw) < 10 else
           "The return-weighted policy does better: steps followed by long episodes count for more, so the trees "
           "imitate the controller rather than the pushes." if rw > bc else
           "Here behaviour cloning does better; lesson 09 looks at when a larger p helps and when it hurts.")
display(Markdown(
    f"The data's episodes last **{returns.mean():.0f}** steps on average (median {np.median(returns):.0f}), "
    f"far below the task's 500. Behaviour cloning balances for **{bc:.0f}** steps, RWDTP with $p = 1$ for "
    f"**{rw:.0f}**; their fits took {bc_fit:.1f} s and {rw_fit:.1f} s. " + verdict
    + (" Both beat the data they learned from: a policy acts the same way every time, while the data's episodes "
       "were cut short by pushes that the policy does not make." if min(bc, rw) > returns.mean() else "")))
"""),
md(r"""
Lesson 01 takes the two fits apart step by step, with plain XGBoost calls you can check against the package.
"""),
md(r"""
## Section 5 · The map of the course

Take the lessons in order; each says what it needs first. Each lesson's first cell gives its run time on this
course's 2-core CPU, full mode and quick mode (its first code cell prints which mode it runs in, its last one how
long the run took); the table below reads each lesson's stored full-mode run from its cell timestamps
(`benchmarks/notebook_times.py`, as the README's table does).
"""),
code(r"""
# The map, with each lesson's stored full-mode run time (from its cells' timestamps; the datasets were on disk)
import importlib.util

from dtp_course.config import REPO_ROOT

spec = importlib.util.spec_from_file_location("notebook_times", REPO_ROOT / "benchmarks" / "notebook_times.py")
notebook_times = importlib.util.module_from_spec(spec)
spec.loader.exec_module(notebook_times)

COURSE = [  # (notebook, lesson, you need, you learn)
    ("00_start_here", "Start here (this one)", "—", "offline RL, weighting and conditioning"),
    ("01_cartpole_pendulum", "CartPole and Pendulum", "00", "returns and weights by hand; RWDTP and RCDTP as plain XGBoost fits"),
    ("02_mujoco_locomotion", "MuJoCo locomotion", "01", "D4RL-style datasets, the paper's Table 1"),
    ("03_adroit", "Adroit", "01 (02 helps)", "scripted hand demonstrators, expert data"),
    ("04_franka_kitchen", "Franka Kitchen", "02", "multi-task data: complete, partial, mixed"),
    ("05_maze2d", "Maze2d", "02", "sparse rewards; trees against %BC and a Decision Transformer"),
    ("06_racecar", "Racecar", "01", "zero-shot transfer to unseen tracks"),
    ("07_drone", "Drone", "01", "changing a goal through the observation"),
    ("08_delayed_rewards", "Delayed rewards", "02", "what weighting and conditioning need from rewards"),
    ("09_return_power_p", "The return power p", "02", "from behaviour cloning upwards; trees K and depth D"),
    ("10_speed", "Speed", "02", "inference per action, against neural baselines"),
    ("11_explainability", "Explainability", "01, 02", "reading the trees"),
    ("12_return_conditioning", "Return conditioning", "01, 02", "asking RCDTP for different returns"),
    ("13_iql_guided", "A critic's help", "02, 09", "an IQL critic choosing among the trees' actions"),
    ("14_when_trees_work", "When trees work, and when they fail", "01, 02, 05", "the evidence of the whole course, and open questions"),
]
rows, total = [], 0.0
for stem, lesson, needs, learns in COURSE:
    minutes = notebook_times.notebook_time(REPO_ROOT / "notebooks" / f"{stem}.ipynb")[0]
    total += minutes or 0.0
    shown = ("this run" if stem.startswith("00") else "not stored" if minutes is None
             else "< 0.1" if minutes < 0.05 else f"{minutes:.1f}")
    rows.append(f"| {stem[:2]} | [{lesson}]({stem}.ipynb) | {needs} | {learns} | {shown} |")
display(Markdown("| # | lesson | you need | you learn | stored run (min) |\n|---|---|---|---|---|\n"
                 + "\n".join(rows) + f"\n| | all lessons after this one | | | **{total:.1f}** |"))
"""),
md(r"""
**How to run it.** `python -m pip install -r environment.txt`, then `jupyter lab notebooks/`. Set
`DTP_QUICK=1` in the environment for small datasets and short evaluations (what the tests use);
`pytest` runs every lesson that way.
"""),
md(r"""
## Exercises

Each exercise has a check: the cell with `None` in it fails until you fill it in. A worked solution follows,
folded away.

### Exercise 1 · Weights by hand

Four steps with returns $R = (0, 5, 10, 20)$. Compute the RWDTP weights $w = \tilde R^{\,p}$ for $p = 2$,
without `return_weights`.
"""),
code(r"""
def check_weights(weights):
    assert weights is not None, "set your_weights first"
    weights = np.asarray(weights, dtype=float)
    assert weights.shape == (4,), "one weight per step"
    assert np.allclose(weights, return_weights(np.array([0.0, 5.0, 10.0, 20.0]), 2.0)), \
        "min-max scale R to [0, 1], then raise it to the power p"
    print("correct:", weights)
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
R = np.array([0.0, 5.0, 10.0, 20.0])
p = 2.0
your_weights = None  # your code
check_weights(your_weights)
"""),
code(r"""
# Worked solution: scale with the data's minimum and maximum, then take the power
R = np.array([0.0, 5.0, 10.0, 20.0])
check_weights(((R - R.min()) / (R.max() - R.min())) ** 2.0)
""", hidden=True),
md(r"""
### Exercise 2 · A return-conditioned target, step by step

RCDTP is asked for a start target of 10. Its first three steps earn the rewards $r = (1, 1, 0)$. Give the
targets it is fed at steps 0, 1, 2 and 3 (four numbers). **Think first:** what does a step without reward do
to the target?
"""),
code(r"""
def check_targets(targets):
    assert targets is not None, "set your_targets first"
    targets = np.asarray(targets, dtype=float)
    assert targets.shape == (4,), "one target per step: steps 0, 1, 2 and 3"
    assert targets[0] == 10, "step 0 is fed the start target itself"
    assert np.allclose(targets, 10 - np.concatenate([[0.0], np.cumsum([1.0, 1.0, 0.0])])), \
        "after each step: target <- target - reward"
    print("correct:", targets)
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
your_targets = None  # your code
check_targets(your_targets)
"""),
code(r"""
# Worked solution: subtract each reward once it is earned; a step without reward leaves the target as it was
targets = [10.0]
for r in (1.0, 1.0, 0.0):
    targets.append(targets[-1] - r)
check_targets(targets)
""", hidden=True),
md(r"""
## Takeaways
- Offline RL learns from a fixed dataset, without trying anything new; acting differently from the data is
  where it gets hard (distribution shift).
- Behaviour cloning copies the data's average. Weighting (RWDTP) chooses which actions to copy; conditioning
  (RCDTP) lets you ask for the return you want.
- Both are supervised fits of boosted trees: no gradient steps, seconds to minutes on a CPU.

## Questions
1. Why can an offline method not simply try an action to see whether it is good?
2. What does RWDTP become when $p = 0$?
3. In RCDTP, what happens to the target after a step that earned reward $r_t$?
4. Why might imitating only the best episodes be worse than weighting all of them?

Terms: the [glossary](glossary.md). Before you read a table of scores: [how to read our numbers](reading_our_numbers.md).

## Further reading
Koirala & Fleming, *Solving Offline Reinforcement Learning with Decision Tree Regression* (CoRL 2024), sections
1-3; Levine et al., *Offline Reinforcement Learning: Tutorial, Review, and Perspectives on Open Problems* (2020);
Emmons et al., *RvS: What is Essential for Offline RL via Supervised Learning?* (2022).
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
print(f"this run took {(time.perf_counter() - lesson_start) / 60:.1f} min")
"""),
]
write(sys.argv[1] if len(sys.argv) > 1 else str(Path(__file__).resolve().parents[2] / "notebooks") + "/" + "00_start_here.ipynb", cells)
