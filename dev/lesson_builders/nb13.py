import sys; from pathlib import Path; sys.path.insert(0, str(Path(__file__).resolve().parent))
from nbbuild import md, code, write

cells = [
md(r"""
# 13 · Trees with a critic: DTP + IQL on non-expert data

**You need:** [02 · MuJoCo locomotion](02_mujoco_locomotion.ipynb) and [09 · The return power p](09_return_power_p.ipynb).
**Run time:** about 2½ minutes in full mode on a 2-core CPU with the dataset on disk (one RWDTP fit, an
IQL critic of 5,000 gradient steps and about 40 live episodes; the grid of Section 4 is read from
`results/iql_test.csv`); quick mode about a minute. The last cell prints this run's. **Next:** [14 · When trees work](14_when_trees_work.ipynb).
Terms: [glossary](glossary.md). Scores and their ±: [how to read our numbers](reading_our_numbers.md).

**What you will learn**
- the paper's appendix idea: let an offline critic (IQL, trained by d3rlpy) choose among a few actions sampled
  around the tree policy's action, so the policy stays near the data but leans towards higher value;
- how to build it in a few lines (`dtp_course.guided.CriticGuided`) and check one guided step by hand;
- what a critic needs before its choices help, read from a grid whose critics train for 50,000 gradient steps;
- how far the chosen actions move from the data's actions.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
import time

from dtp_course.config import quick_mode

lesson_start = time.perf_counter()
print("mode:", "quick (DTP_QUICK=1: small dataset, a 1,000-step critic, 1 episode per policy)" if quick_mode()
      else "full")
"""),
md(r"""
## Setup

The data are hopper's medium-replay set (`v1`: the SAC run's replay buffer up to the medium checkpoint,
`data/cards/locomotion.md`). RWDTP uses the setting chosen for this set on validation episodes
(`results/table1_validation.csv`, and the trees' size in `results/table1_size_validation.csv`); it is printed below.
"""),
code(r"""
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from IPython.display import Markdown, display

from dtp_course import RWDTP, evaluate, load_dataset, plots
from dtp_course.baselines import train_baseline
from dtp_course.config import REPO_ROOT, pick
from dtp_course.errors import DTPError
from dtp_course.experiments import grids, paper
from dtp_course.experiments.grid import BLOCKS, committed_results
from dtp_course.experiments.settings import GUIDED, LOCOMOTION, iql_test_budget
from dtp_course.experiments.tables import beyond_noise, planned_rows, summarize_fits
from dtp_course.guided import CriticGuided

DATA_ID = "dtp/hopper/medium-replay-v1"
TEST_SEED = BLOCKS["test"][0]
replay = load_dataset(DATA_ID)
with committed_results():   # the committed choice of both validation stages (lesson 02)
    chosen = grids.table1_chosen()
RWDTP_SETTINGS = {**LOCOMOTION.tree("rwdtp"), **chosen[(DATA_ID, "rwdtp")]}
print("RWDTP, chosen on validation episodes:", RWDTP_SETTINGS)
print("guided sampling (the paper's):", GUIDED)
budget = iql_test_budget()
print(f"the grid's critic budget in this mode: {budget.steps:,} gradient steps (a cap of {budget.seconds:,} s "
      "only stops a starved run)")
replay
"""),
md(r"""
## Section 1 · The two parts: a tree policy and a critic

IQL (Kostrikov et al. 2022) learns a critic $Q(s, a)$ from the data alone: an expectile regression of a value
$V(s)$ on $Q$, and a TD target that only uses actions in the data,

$$L_V = \mathbb E\bigl[\,|\tau - \mathbb 1(Q(s,a) < V(s))|\,(Q(s,a) - V(s))^2\bigr], \qquad
L_Q = \mathbb E\bigl[(r + \gamma (1 - d)\, V(s') - Q(s,a))^2\bigr],$$

with $d = 1$ where the episode terminated at $s'$. IQL's own actor (the third bar below) is an advantage-weighted
regression on the data's actions, $\max_\pi \mathbb E\bigl[e^{\beta (Q(s,a) - V(s))} \log \pi(a \mid s)\bigr]$.
We use only its critic, which d3rlpy exposes as `predict_value(observations, actions)`. Here the critic trains
for **5,000 gradient steps** (quick mode 1,000; the cell prints the seconds), enough to show the mechanism. The
grid of Section 4 gives each critic ten times as many (printed in the Setup cell). Both budgets count steps, not
seconds, so the same seed gives the same critic on a busy machine too.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
rwdtp = RWDTP(**RWDTP_SETTINGS, seed=0, verbose=False).fit(replay)
iql = train_baseline("iql", replay, seed=0, progress=False, steps=pick(5_000, 1_000), seconds=600)
print(f"RWDTP fit {rwdtp.fit_time_:.1f} s; IQL {iql.steps_} gradient steps in {iql.fit_time_:.0f} s")
"""),
md(r"""
## Section 2 · One guided step, by hand

Sample $N$ actions around the tree's action (Gaussian, std $\sigma$, clipped to the action box), ask the critic for
each one's value, keep the best:

$$a_i = \mathrm{clip}\bigl(\pi(s) + \sigma\,\epsilon_i\bigr),\quad \epsilon_i \sim \mathcal N(0, I), \qquad
a = \arg\max_i Q(s, a_i),$$

with the paper's $N = 10$, $\sigma = 0.2$.
"""),
code(r"""
state = replay.observations[123]
rng = np.random.default_rng(0)
proposal = rwdtp.act(state)                                             # (3,) the tree's action
n, std = GUIDED["n_samples"], GUIDED["std"]
low, high = replay.action_space.low, replay.action_space.high
candidates = np.clip(proposal + std * rng.normal(size=(n, proposal.shape[0])), low, high).astype(np.float32)
values = iql.algo_.predict_value(np.repeat(state[None], n, axis=0), candidates)
table = pd.DataFrame(candidates, columns=["thigh", "leg", "foot"]).assign(**{"Q(s, a)": values})
print("tree's action:", proposal.round(3), " critic's pick: row", int(values.argmax()))
table.round(3)
"""),
md(r"""
`CriticGuided` does exactly this for a batch of states at every step.

**Think first:** the critic saw only the data's actions. What can it say about an action the data never took?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
rwdtp_iql = CriticGuided(rwdtp, iql, **GUIDED, seed=0)
episodes = pick(10, 1)
live = {name: evaluate(policy, replay, episodes=episodes, seed=TEST_SEED, progress=False)
        for name, policy in {"RWDTP": rwdtp, "RWDTP + IQL": rwdtp_iql, "IQL (its own actor)": iql}.items()}
live_table = pd.DataFrame({name: {"score": r.mean_score, "± se": r.score_sem, "D4RL scale": paper.d4rl_score(DATA_ID, r.returns).mean()}
                           for name, r in live.items()}).T
ax = live_table["score"].plot.bar(yerr=live_table["± se"], capsize=3, color="tab:purple", figsize=(6, 3), rot=0)
ax.set(ylabel="normalized score, our scale\n(error bars: ± 1 se over episodes)",
       title=f"hopper medium-replay, live: a {iql.steps_:,}-step critic, {episodes} test episodes")
plots.second_scale(ax, DATA_ID, replay.ref_min_score, replay.ref_max_score)   # one robot: the scales map exactly
live_table.round(1)
"""),
md(r"""
## Section 3 · How far from the data do the actions move?

For states of the dataset, the distance between the policy's action and the action the data took there, for
RWDTP with and without the critic. The samples spread the actions by $\sigma = 0.2$ per joint; noise alone
moves an action by about $\sigma\sqrt{3} \approx 0.35$ over hopper's three joints (root mean square). Distances
add in quadrature, so a critic that picked at random would move a typical distance $d$ to about
$\sqrt{d^2 + 0.35^2}$.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
rows = np.random.default_rng(0).choice(len(replay), size=pick(5_000, 500), replace=False)
states, taken = replay.observations[rows], replay.actions[rows]
guided = CriticGuided(rwdtp, iql, **GUIDED, seed=0).reset()
distances = {"RWDTP vs data": np.linalg.norm(rwdtp.predict(states) - taken, axis=1),
             "RWDTP + IQL vs data": np.linalg.norm(guided.act(states) - taken, axis=1)}
ax = plots.action_distances(distances, title="hopper medium-replay: distance to the data's action, per state")
pd.DataFrame({k: {"median": np.median(v), "90th percentile": np.percentile(v, 90)} for k, v in distances.items()}).round(3)
"""),
md(r"""
## Section 4 · The six non-expert datasets, under the protocol

`dtp-course reproduce iql-test --seeds 0 1 2` runs RWDTP and RCDTP (the settings chosen on validation episodes),
each alone and guided by an IQL critic, and IQL alone, on the medium and medium-replay sets of all three robots:
three data per cell (fit 0: as stored; fits 1-2: bootstrap resamples of the episodes), 50 test episodes each,
each critic trained for 50,000 gradient steps. The paper's averages over its six D4RL datasets are on D4RL's
scale: compare them with our **D4RL-scale** column, and remember the data differ.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
path = REPO_ROOT / "results" / "iql_test.csv"
columns = ["dataset_id", "algorithm", "fit", "block", "episodes", "score", "score_d4rl", "score_sem", "gradient_steps",
           "fit_seconds"]
try:
    with committed_results():   # the cells of the committed choice, in quick mode too
        expected = pd.DataFrame(grids.iql_test_cells((0, 1, 2)))[["dataset_id", "algorithm", "fit"]]
    grid = planned_rows("iql-test", pd.read_csv(path))[columns] if path.exists() else pd.DataFrame(columns=columns)
except DTPError as error:   # the cells follow the validation choice: no choice, no cells yet
    expected, grid = pd.DataFrame(columns=["dataset_id", "algorithm", "fit"]), pd.DataFrame(columns=columns)
    print("not yet:", error)
done = expected.merge(grid, on=["dataset_id", "algorithm", "fit"], how="left")
complete = len(expected) > 0 and done["score"].notna().all()
print(f"{done['score'].notna().sum()} of {len(expected)} cells run; test episodes per fit: "
      f"{', '.join(map(str, sorted(done['episodes'].dropna().astype(int).unique()))) or 'none yet'}")
critics = done[(done["algorithm"] == "iql") & done["score"].notna()]   # each guided cell uses its fit's critic
if len(critics):
    print(f"the {len(critics)} critics{'' if complete else ' trained so far'}: {critics['gradient_steps'].min():,.0f} to "
          f"{critics['gradient_steps'].max():,.0f} gradient steps, {critics['fit_seconds'].min():.0f} to "
          f"{critics['fit_seconds'].max():.0f} s each (IQL's authors train for {paper.IQL_GRADIENT_STEPS:,})")
summary = (done.dropna(subset=["score"]).groupby(["dataset_id", "algorithm"])
               .agg(score=("score", "mean"), sd=("score", "std"), **{"se of one fit": ("score_sem", "mean")},
                    score_d4rl=("score_d4rl", "mean"), sd_d4rl=("score_d4rl", "std"), fits=("fit", "nunique"))
               .round(1))
summary   # mean and sd over fits (our scale, D4RL's); se of one fit: over its 50 test episodes, averaged over fits
"""),
md(r"""
The same cells as a picture, on both scales: our references above, D4RL's below (three robots share the plot, so
each scale gets its own panel). Within each set, compare each tree with its guided version beside it.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
order = [a for a in ("rwdtp", "rwdtp+iql", "rcdtp", "rcdtp+iql", "iql") if a in summary.index.get_level_values(1)]
if order:
    colours = {"rwdtp": "tab:blue", "rwdtp+iql": "lightsteelblue", "rcdtp": "tab:orange", "rcdtp+iql": "navajowhite",
               "iql": "tab:gray"}
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for ax, (mean, sd, scale) in zip(axes, (("score", "sd", "our scale"), ("score_d4rl", "sd_d4rl", "D4RL's scale"))):
        means = summary[mean].unstack("algorithm")[order]
        spread = summary[sd].unstack("algorithm")[order].fillna(0)   # one fit: no spread yet
        names = [i.split("/", 1)[1].rsplit("-v", 1)[0].replace("/", " ") for i in means.index]
        means.set_axis(names).plot.bar(yerr=spread.set_axis(names), capsize=2, rot=20, ax=ax, legend=False,
                                       color=[colours[a] for a in order])
        ax.set(ylabel=f"normalized score,\n{scale}", xlabel="")
    axes[0].set_title("Trees alone and guided by an IQL critic, test block\n(bars: mean over fits; lines: ± sd over fits)",
                      fontsize=10)
    axes[0].legend(fontsize=8, loc="center left", bbox_to_anchor=(1, 0.5))
    fig.tight_layout()
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
def sets_where(cells, higher, lower):
    # the sets on which `higher` beats `lower` beyond the noise (two standard errors of the difference of fit means)
    return [d for d in sorted({d for d, _ in cells.index})
            if (d, higher) in cells.index and (d, lower) in cells.index
            and beyond_noise(cells.loc[(d, higher)], cells.loc[(d, lower)])]


short = lambda d: d.split("/", 1)[1].rsplit("-v", 1)[0].replace("/", " ")  # noqa: E731
named = lambda sets: f" ({', '.join(map(short, sets))})" if sets else ""  # noqa: E731


if complete:
    # the six-set average of each fit, then its mean and sd over the three fits, on both scales
    per_fit = done.groupby(["algorithm", "fit"])[["score", "score_d4rl"]].mean().groupby("algorithm")
    averages = pd.DataFrame({"our scale, mean": per_fit["score"].mean(), "our scale, sd over fits": per_fit["score"].std(),
                             "D4RL scale, mean": per_fit["score_d4rl"].mean(),
                             "D4RL scale, sd over fits": per_fit["score_d4rl"].std(),
                             "paper (D4RL scale, D4RL data)": pd.Series(paper.IQL_AVERAGES)}).round(1)
    display(averages)
    ours, own = averages["D4RL scale, mean"], averages["our scale, mean"]
    gain = {tree: ours[f"{tree}+iql"] - ours[tree] for tree in ("rwdtp", "rcdtp")}
    sd = averages["D4RL scale, sd over fits"]
    fits = done.groupby("algorithm")["fit"].nunique()
    # a gain counts when it exceeds twice the standard error of the difference of the two fit means
    real = {tree: abs(gain[tree]) > 2 * np.hypot(sd[tree] / np.sqrt(fits[tree]),
                                                 sd[f"{tree}+iql"] / np.sqrt(fits[f"{tree}+iql"]))
            for tree in gain}
    display(Markdown(
        f"Averages over the six sets, D4RL scale: RWDTP **{ours['rwdtp']:.1f}** → with the critic "
        f"**{ours['rwdtp+iql']:.1f}** ({gain['rwdtp']:+.1f}); RCDTP **{ours['rcdtp']:.1f}** → "
        f"**{ours['rcdtp+iql']:.1f}** ({gain['rcdtp']:+.1f}); IQL alone **{ours['iql']:.1f}** (the table gives "
        f"each average's sd over fits; on our scale {own['rwdtp']:.1f} → {own['rwdtp+iql']:.1f} and "
        f"{own['rcdtp']:.1f} → {own['rcdtp+iql']:.1f}, IQL {own['iql']:.1f}). The paper, on D4RL's scale: "
        f"{paper.IQL_AVERAGES['rwdtp']:.1f} → {paper.IQL_AVERAGES['rwdtp+iql']:.1f} and "
        f"{paper.IQL_AVERAGES['rcdtp']:.1f} → {paper.IQL_AVERAGES['rcdtp+iql']:.1f}. Beyond twice the standard "
        f"error of the difference (sd over fits / √fits): RWDTP's change {'yes' if real['rwdtp'] else 'no'}, "
        f"RCDTP's {'yes' if real['rcdtp'] else 'no'}."))
    # per set: does the critic move each tree beyond the noise (two standard errors of the difference of fit means)?
    cells = summarize_fits(done).set_index(["dataset_id", "algorithm"])
    for tree in ("rwdtp", "rcdtp"):
        sets = sorted({d for d, a in cells.index if a == tree and (d, f"{tree}+iql") in cells.index})
        up, down = sets_where(cells, f"{tree}+iql", tree), sets_where(cells, tree, f"{tree}+iql")
        display(Markdown(f"Per set, the critic raises {tree.upper()} beyond the noise on **{len(up)} of {len(sets)}**"
                         + named(up) + f" and lowers it on **{len(down)}**" + named(down)
                         + "."))
else:
    display(Markdown("The grid is not complete yet; the table above lists the cells that have run."))
"""),
md(r"""
**A control: the noise without the choice.** With one sample ($N = 1$) the critic has nothing to choose, and the
policy is its tree plus the same Gaussian noise ($\sigma = 0.2$). `dtp-course reproduce iql-noise-test` plays that
control with the same trees and the same critics, on the same test episodes. A guided policy above its control
means the critic's pick beats a random one; a control that falls as far as the guided policy means the noise,
not the critic, does the harm.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
control_path = REPO_ROOT / "results" / "iql_noise_test.csv"
control = (planned_rows("iql-noise-test", pd.read_csv(control_path)).reindex(columns=columns) if control_path.exists()
           else pd.DataFrame(columns=columns))
if len(control):
    noisy = lambda tree: f"{tree} + noise (N = 1)"  # noqa: E731
    control["algorithm"] = control["algorithm"].str.replace("+iql", "").map(noisy)
    control_fits = control.groupby(["dataset_id", "algorithm"])["fit"].nunique()
    print(f"the control: {len(control)} rows; fits per cell: {', '.join(map(str, sorted(control_fits.unique())))}; "
          f"test episodes per fit: "
          f"{', '.join(map(str, sorted(control['episodes'].dropna().astype(int).unique())))}")
    cells = summarize_fits(pd.concat([done.dropna(subset=["score"]), control])).set_index(["dataset_id", "algorithm"])
    order = [name for tree in ("rwdtp", "rcdtp") for name in (tree, noisy(tree), f"{tree}+iql")]
    for column, scale in (("score", "our scale"), ("score_d4rl", "D4RL's scale")):
        print(f"mean over fits, {scale}:")
        display(cells[column].unstack("algorithm").reindex(columns=order).round(1))
    lines = []
    for tree in ("rwdtp", "rcdtp"):
        sets = [d for d, a in cells.index if a == noisy(tree) and (d, f"{tree}+iql") in cells.index]
        chosen_better = sets_where(cells, f"{tree}+iql", noisy(tree))
        worse = sets_where(cells, noisy(tree), f"{tree}+iql")
        hurt = sets_where(cells, tree, noisy(tree))
        lines.append(f"- {tree.upper()}: the critic's pick of {GUIDED['n_samples']} beats one random sample beyond "
                     f"the noise on **{len(chosen_better)} of {len(sets)}** sets and loses to it on **{len(worse)}**; the "
                     f"noise alone lowers the tree beyond the noise on **{len(hurt)} of {len(sets)}**.")
    display(Markdown("\n".join(lines)))
else:
    print("the control grid has not run yet: dtp-course reproduce iql-noise-test --seeds 0 1 2")
"""),
md(r"""
## Takeaways
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
lines = []
if complete:
    both = summarize_fits(pd.concat([done.dropna(subset=["score"]), control])).set_index(["dataset_id", "algorithm"])
    n_sets = done["dataset_id"].nunique()
    for tree in ("rwdtp", "rcdtp"):
        up, down = sets_where(both, f"{tree}+iql", tree), sets_where(both, tree, f"{tree}+iql")
        line = (f"- On our {n_sets} sets the 50,000-step critics raised {tree.upper()} beyond the noise on "
                f"**{len(up)}**{named(up)} and lowered it on **{len(down)}**{named(down)}")
        if len(control):
            worse = sets_where(both, noisy(tree), f"{tree}+iql")
            line += (f"; the guided policy fell below its own control (the same noise, no choice) on "
                     f"**{len(worse)}**{named(worse)}"
                     + (": there the critic's pick was worse than a random sample" if worse else ""))
        lines.append(line + ".")
display(Markdown(
    "- Guiding a tree policy with a critic is a wrapper: sample around the tree's action, keep the critic's "
    "favourite. The tree keeps the policy near the data; the critic only chooses within a small ball around it.\n"
    + "\n".join(lines or ["- Section 4's verdicts appear here once its grid is complete."])))
"""),
md(r"""
- The critic's choice is only as good as its values. A critic trained briefly (Sections 1-3) has seen few
  updates. The grid of Section 4 gives each critic 50,000 gradient steps (Section 4 prints the seconds each took), a
  twentieth of the million IQL's authors train for (Section 4 prints both counts): read its result as trees
  guided by a critic trained on a CPU's budget, not by IQL as published.
- More candidates help only if the critic ranks them right: with a poor critic, more samples make it likelier to
  find an action it over-values (Exercise 1 lets you look, on a few episodes).

## Exercises

### Exercise 1 · How many candidates?

Write `score_vs_samples(ns)`: for each $N$ in `ns`, the mean score of `CriticGuided(rwdtp, iql, n_samples=N,
std=0.2, seed=0)` over `pick(3, 1)` test episodes (`seed=TEST_SEED`). Return a DataFrame with columns `n_samples`
and `score`. **Think first:** what is the guided policy with $N = 1$?
"""),
code(r"""
def check_samples(table):
    assert table is not None, "return the DataFrame"
    assert list(table["n_samples"]) == [1, 10], "one row per N, in order"
    for n, score in zip(table["n_samples"], table["score"]):
        expected = evaluate(CriticGuided(rwdtp, iql, n_samples=n, std=0.2, seed=0), replay, episodes=pick(3, 1),
                            seed=TEST_SEED, progress=False).mean_score
        assert np.isclose(score, expected), f"N = {n}: evaluate(..., episodes=pick(3, 1), seed=TEST_SEED).mean_score"
    print(table.round(1).to_string(index=False))
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
def score_vs_samples(ns):
    return None  # your code

check_samples(score_vs_samples([1, 10]))
"""),
code(r"""
# Worked solution
def score_vs_samples(ns):
    rows = []
    for n in ns:
        guided = CriticGuided(rwdtp, iql, n_samples=n, std=0.2, seed=0)
        rows.append({"n_samples": n, "score": evaluate(guided, replay, episodes=pick(3, 1), seed=TEST_SEED,
                                                       progress=False).mean_score})
    return pd.DataFrame(rows)

check_samples(score_vs_samples([1, 10]))
# With N = 1 the critic has nothing to choose: the policy is RWDTP plus Gaussian noise of std 0.2.
""", hidden=True),
md(r"""

### Exercise 2 · `CriticGuided` by hand

Write `by_hand(observation, n_samples, std, seed)`: what
`CriticGuided(rwdtp, iql, n_samples=n_samples, std=std, seed=seed).reset().act(observation[None])[0]` returns,
without calling it: a fresh `np.random.default_rng(seed)`, noise of shape `(1, n_samples, 3)` times `std` added
to the tree's action, clipped to $[-1, 1]$, the critic's values, the argmax. The check tries other states, sample
counts, widths and seeds than Section 2's.
"""),
code(r"""
def check_by_hand(by_hand):
    assert by_hand is not None, "write by_hand(observation, n_samples, std, seed) first"
    last = len(replay.observations) - 1
    for row, n_samples, std, seed in ((123, 10, 0.2, 0), (7, 5, 0.1, 1), (last // 2, 20, 0.3, 2), (last, 1, 0.2, 3)):
        observation = replay.observations[row]
        expected = CriticGuided(rwdtp, iql, n_samples=n_samples, std=std, seed=seed).reset().act(observation[None])[0]
        assert np.allclose(by_hand(observation, n_samples, std, seed), expected, atol=1e-6), \
            f"state {row}, {n_samples} samples, std {std}, seed {seed}: noise (1, n, 3) x std, clip, argmax of Q"
    print("correct on four states, sample counts, widths and seeds")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
by_hand = None  # your function
check_by_hand(by_hand)
"""),
code(r"""
# Worked solution
def by_hand(observation, n_samples, std, seed):
    noise = np.random.default_rng(seed).normal(size=(1, n_samples, 3))
    candidates = np.clip(rwdtp.act(observation[None])[:, None, :] + std * noise, -1, 1).astype(np.float32)[0]
    values = iql.algo_.predict_value(np.repeat(observation[None], n_samples, axis=0), candidates)
    return candidates[values.argmax()]


check_by_hand(by_hand)
""", hidden=True),
md(r"""
## Questions
1. Why does sampling actions around the tree's action keep the policy close to the data?
2. Did the 5,000-step critic help or hurt RWDTP in Section 2? Did the 50,000-step critics of Section 4? What
   would explain a difference?
3. What can a critic add that return weighting cannot, and what must be true of the critic for it to help?
4. Why compare our averages with the paper's on D4RL's scale, and why is that comparison still loose?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
print(f"this run: {(time.perf_counter() - lesson_start) / 60:.1f} minutes")
"""),
md(r"""
**Next:** [14 · When trees work](14_when_trees_work.ipynb).
"""),
]
write(sys.argv[1] if len(sys.argv) > 1 else str(Path(__file__).resolve().parents[2] / "notebooks") + "/" + "13_iql_guided.ipynb", cells)
