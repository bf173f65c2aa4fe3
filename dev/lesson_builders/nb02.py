import sys; from pathlib import Path; sys.path.insert(0, str(Path(__file__).resolve().parent))
from nbbuild import md, code, write

cells = [
md(r"""
# 02 · MuJoCo locomotion: the paper's Table 1 on data made here

**You need:** [01 · CartPole and Pendulum](01_cartpole_pendulum.ipynb). **Run time:** about half a minute in full
mode on a 2-core CPU with its dataset on disk, about 3 minutes when the first use makes it; quick mode, which
makes a small replay set, about 1 minute. The last cell prints this run's.
**Next:** [03 · Adroit](03_adroit.ipynb). Terms: [glossary](glossary.md). Scores and their ±:
[how to read our numbers](reading_our_numbers.md).

**What you will learn**
- how D4RL defines its four locomotion datasets (*medium*, *medium-replay*, *medium-expert*, *expert*) from one
  SAC training run, and how this course made the same four from SAC runs trained here;
- to read a score on two scales: ours (100 = our expert) and D4RL's (100 = D4RL's expert);
- that RWDTP on a replay buffer is one weighted XGBoost fit, and why the weights can beat the data;
- Table 1 under a held-out protocol: settings chosen on validation episodes, three fits per cell that
  differ by their data, 50 test episodes each, beside the paper's numbers;
- which of the paper's claims hold on our data.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
import time

from dtp_course.config import quick_mode

lesson_start = time.perf_counter()
print("mode:", "quick (DTP_QUICK=1: a small replay set, 2 evaluation episodes)" if quick_mode() else "full")
"""),
md(r"""
## Setup
"""),
code(r"""
import json

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import xgboost as xgb
from IPython.display import Markdown, display

from dtp_course import RWDTP, evaluate, load_dataset, plots
from dtp_course.config import REPO_ROOT, pick
from dtp_course.experiments import paper, protocol
from dtp_course.experiments.grid import BLOCKS
from dtp_course.experiments.settings import LOCOMOTION
from dtp_course.experiments.tables import beyond_noise, planned_rows, summarize_fits, unfinished, unfinished_note
from dtp_course.policies import rwdtp_weights

ROBOTS, KINDS = protocol.ROBOTS, protocol.KINDS
RESULTS = REPO_ROOT / "results"
TEST_SEED, TEST_EPISODES = BLOCKS["test"][0], pick(10, 2)   # live; the grid uses 50 per fit
"""),
md(r"""
## Section 1 · Demonstrators trained here

D4RL's locomotion data come from one Soft Actor-Critic (SAC) run per robot, trained online. We cannot download
them, so each robot has a SAC run of its own, trained on this machine (`dtp-course demonstrators train ROBOT`,
seeded and resumable; `data/cards/locomotion.md` tells the whole story). From the run we take what D4RL took:

- **expert**: the best checkpoint, re-scored on noise-free episodes (the table gives how many);
- **medium**: the checkpoint at about a third of the expert's return;
- **medium-replay**: every transition the run stored in its replay buffer up to the medium checkpoint, with the
  actions as taken: the exploration of a learner, from falling at once to medium play;
- **medium-expert**: medium's episodes, then expert's.

The expert's return on D4RL's scale says how strong our demonstrator is in D4RL's units (100 = D4RL's expert).
"""),
code(r"""
rows = []
for robot in ROBOTS:
    run = json.loads((REPO_ROOT / "data" / "demonstrators" / f"{robot}-sac.json").read_text())
    low, high = paper.D4RL_REFERENCES[robot]
    rows.append({"robot": robot, "expert step": run["expert"]["step"], "episodes scored": run["evaluation"]["episodes"],
                 "expert return": run["expert"]["return_mean"], "expert return sd": run["expert"]["return_std"],
                 "expert, D4RL's scale": 100 * (run["expert"]["return_mean"] - low) / (high - low),
                 "medium step": run["medium"]["step"], "medium return": run["medium"]["return_mean"],
                 "replay steps": run["replay"]["steps"]})
demonstrators = pd.DataFrame(rows).set_index("robot")
demonstrators.round(1)
"""),
code(r"""
from dtp_course.demonstrators import sac_robots

fig, axes = plt.subplots(1, 3, figsize=(15, 3.2))
for ax, robot in zip(axes, ROBOTS):
    curve = pd.read_csv(REPO_ROOT / "data" / "demonstrators" / f"{robot}-sac-curve.csv")
    episodes = sac_robots.ROBOTS[robot].config.eval_episodes
    ax.plot(curve["step"], curve["eval_return_mean"], label=f"evaluation ({episodes} episodes, no noise)")
    run = json.loads((REPO_ROOT / "data" / "demonstrators" / f"{robot}-sac.json").read_text())
    for kind, colour in (("medium", "tab:orange"), ("expert", "tab:green")):
        ax.axvline(run[kind]["step"], color=colour, linestyle="--", label=f"{kind} checkpoint")
    ax.set(title=f"{robot}: SAC learning curve", xlabel="environment steps", ylabel="return")
axes[0].legend(fontsize=7);
"""),
md(r"""
## Section 2 · The twelve datasets, on two scales

A normalized score maps a return $R$ to

$$\text{score}(R) = 100\,\frac{R - R_\text{random}}{R_\text{expert} - R_\text{random}} ,$$

where the references are a uniform random policy and an expert. On **our scale** the expert is ours (the
noise-free expert actor); on **D4RL's scale** it is D4RL's published expert return. The table gives each
dataset's mean episode return on both (`dtp-course datasets describe ... --out results/locomotion_datasets.csv`).

**Think first:** which of the four sets should return weighting help most, and why?
"""),
code(r"""
datasets = pd.read_csv(RESULTS / "locomotion_datasets.csv").set_index("dataset_id")
datasets[["steps", "episodes", "return_mean", "return_max", "return_top10_mean", "score", "score_d4rl"]].round(1)
"""),
md(r"""
The replay set is the interesting one: its mean is low, but its best episodes are far better. Here is hopper's,
loaded live (the first use makes it; the cell prints how long loading took):
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
load_start = time.perf_counter()
data = load_dataset("dtp/hopper/medium-replay-v1")
print(data, f"loaded in {time.perf_counter() - load_start:.0f} s")
plots.episode_returns(data, title="hopper medium-replay: a learner's episodes, worst to medium");
"""),
md(r"""
## Section 3 · The key step on a replay buffer, in plain code

RWDTP weighs sample $n$ by its discounted return $R_n = \sum_{k=n}^{T} \gamma^{k-n} r_k$, summed to the end of
its episode ($\gamma = 1$: the return-to-go), min-max scaled over the whole dataset,
$\tilde R_n = (R_n - \min R) / (\max R - \min R)$, and raised to a power, $w_n = \tilde R_n^{\,p}$; it fits
XGBoost with those weights:

$$\min_f \; \sum_n w_n \, \lVert f(s_n) - a_n \rVert^2 .$$

With $p = 0$ every sample weighs the same: behaviour cloning with trees (**DTP-BC**). Below, one weighted
`XGBRegressor` and the package's `RWDTP` with the same settings, checked to act identically.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
settings = {"gamma": 1.0, "p": 4.0, "n_estimators": 100, "max_depth": 11, "max_bin": 64}
print("settings:", settings)
weights = rwdtp_weights(data.rewards, data.episode_starts, gamma=settings["gamma"], p=settings["p"])
plain = xgb.XGBRegressor(n_estimators=settings["n_estimators"], max_depth=settings["max_depth"],
                         max_bin=settings["max_bin"], tree_method="hist", random_state=0)
start = time.perf_counter()
plain.fit(data.observations, data.actions, sample_weight=weights)
print(f"plain XGBoost: {len(data):,} samples in {time.perf_counter() - start:.1f} s")
rwdtp = RWDTP(**settings, seed=0, verbose=False).fit(data)
same = np.allclose(np.clip(plain.predict(data.observations[:1000]), -1, 1), rwdtp.act(data.observations[:1000]), atol=1e-5)
n_eff = weights.sum() ** 2 / (weights ** 2).sum()
print(f"RWDTP acts as the plain fit: {same}; effective sample size {n_eff:,.0f} of {len(data):,}")
"""),
md(r"""
**Think first:** the episodes of medium-replay average far below the expert (the next cell prints their mean
score). Can a policy fitted on them do much better?

The next cell is a quick demonstration: one fit of each, played on a few episodes of the test block (it prints how
many). Section 5 reports the same cells as the protocol does: 3 fits, 50 test episodes each.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
live = {}
for label, policy in (("RWDTP (p = 4)", rwdtp), ("DTP-BC (p = 0)", RWDTP(**(settings | {"p": 0.0}), seed=0,
                                                                              verbose=False).fit(data))):
    live[label] = evaluate(policy, data, episodes=TEST_EPISODES, seed=TEST_SEED, progress=False)
    print(f"{label:15s}", live[label], f"| D4RL's scale {paper.d4rl_score(data.dataset_id, live[label].returns).mean():.1f}"
          f" | fit {policy.fit_time_:.1f} s")
print(f"the data: mean score {data.normalized_score(data.episode_returns().mean()):.1f} on our scale, "
      f"{paper.d4rl_score(data.dataset_id, data.episode_returns()).mean():.1f} on D4RL's")
"""),
md(r"""
## Section 4 · Choosing the settings on validation episodes

For every dataset, `dtp-course reproduce table1-validation` fitted RWDTP with $\gamma \in \{1, 0.99\}$ and
$p \in \{1, 4\}$, and RCDTP once (K = 1000, D = 6), started at four targets that come from the data alone:
the median, the 90 % quantile and the best of its episode returns, and the best plus 10 % of their range.
Each candidate played episodes of the **validation** block of env seeds (the cell prints how many); the best
per dataset and policy was kept. The reported block (Section 5) was not looked at.
"""),
code(r"""
validation = pd.read_csv(RESULTS / "table1_validation.csv")
cells = protocol.validation_cells(protocol.locomotion_ids())
chosen = protocol.choose(validation.to_dict("records"), cells)
fixed = {a: {k: v for k, v in json.loads(validation.loc[validation["algorithm"] == a, "settings"].iloc[0]).items()
             if k in ("n_estimators", "max_depth", "max_bin")} for a in ("rwdtp", "rcdtp")}
print("fixed for every dataset in this stage (the next one tries other sizes):", fixed)
print("validation episodes per candidate:", *validation["episodes"].unique())
choices = pd.DataFrame([{"dataset": d.split("/", 1)[1], "algorithm": a, **o} for (d, a), o in chosen.items()])
choices.pivot_table(index="dataset", columns="algorithm", values=["gamma", "p", "target"], aggfunc="first",
                    sort=False)
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
rw = choices[choices["algorithm"] == "rwdtp"]
rc = choices[choices["algorithm"] == "rcdtp"]
display(Markdown(
    f"On validation, RWDTP chose $\\gamma = 1$ on {int((rw['gamma'] == 1.0).sum())} of {len(rw)} datasets and "
    f"$p = 4$ on {int((rw['p'] == 4.0).sum())}; RCDTP's start target above the best episode (`q100+10`) won on "
    f"{int((rc['target'] == 'q100+10').sum())}, the best episode (`q100`) on {int((rc['target'] == 'q100').sum())}, "
    f"a lower quantile on {int(rc['target'].isin(['q50', 'q90']).sum())}."))
"""),
md(r"""
### The trees' size: a second validation stage

At each setting just chosen, `dtp-course reproduce table1-size-validation` fitted one smaller and one larger
forest than the paper's (the cell prints them) and played each on the same validation episodes. Twenty episodes
are noisy, so the paper's K and D stay unless a candidate beats them by more than twice the standard error of
the difference,
$$\text{score}_\text{candidate} - \text{score}_\text{paper} > 2\sqrt{\text{se}_\text{candidate}^2 + \text{se}_\text{paper}^2},$$
a default that only a clear gain displaces (`protocol.choose_size`). The test block is still untouched.
"""),
code(r"""
sizes = pd.read_csv(RESULTS / "table1_size_validation.csv")
both_stages = validation.to_dict("records") + sizes.to_dict("records")
scores = protocol.size_scores(both_stages, chosen)
decided = protocol.choose_size(both_stages, chosen)
print("candidates:", {a: [f"K={c['n_estimators']} D={c['max_depth']}" for c in protocol.SIZE_CANDIDATES[a]]
                      for a in ("rwdtp", "rcdtp")})
size_rows = []
for (d, a), entries in scores.items():
    for entry in entries:
        tree = {**LOCOMOTION.tree(a), **entry["size"]}
        size_rows.append({"dataset": d.split("/", 1)[1], "algorithm": a,
                          "size": f"K={tree['n_estimators']} D={tree['max_depth']}" + ("" if entry["size"] else " (paper)"),
                          "ours ± se": f"{entry['score']:.1f} ± {entry['score_sem']:.1f}",
                          "D4RL's": round(entry["score_d4rl"], 1)})
size_table = pd.DataFrame(size_rows)
print("validation scores (our scale ± se over the episodes; D4RL's scale):")
size_table.pivot_table(index="dataset", columns=["algorithm", "size"], values=["ours ± se", "D4RL's"],
                       aggfunc="first", sort=False)
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
changed = {group: overrides for group, overrides in decided.items() if "n_estimators" in overrides}
display(Markdown(
    "On validation the paper's size stayed for every dataset and policy: no candidate beat it beyond the noise."
    if not changed else
    f"A candidate size beat the paper's beyond the noise on {len(changed)} of {len(decided)} dataset and policy "
    "pairs, and the test grids use it there: " + "; ".join(
        f"{d.split('/', 1)[1]} {a.upper()} K={o['n_estimators']} D={o['max_depth']}" for (d, a), o in changed.items())
    + ". Everywhere else the paper's size stayed."))
"""),
md(r"""
## Section 5 · Table 1: three fits, 50 test episodes each, two scales

`dtp-course reproduce table1-test --seeds 0 1 2` (for this grid `--seeds` lists the fits) fitted each chosen
setting on three data (fit 0: the dataset as stored; fits 1 and 2: bootstrap resamples of its episodes) and played
each fit on 50 episodes of the **test** block (the cell prints the counts). DTP-BC ran beside RWDTP at RWDTP's
chosen $\gamma$, which changes nothing at $p = 0$: every weight is 1. `score` and `score_d4rl` are means over the fits;
`sd` is the standard deviation over the fits (data and evaluation together) on our scale, `sd (D4RL)` the same
on D4RL's; `se` is the mean standard error over a fit's 50 episodes (our scale).
"""),
code(r"""
test = planned_rows("table1-test", pd.read_csv(RESULTS / "table1_test.csv"))   # the cells of the choice above
table = summarize_fits(test)
table["robot"], table["kind"] = zip(*table["dataset_id"].str.split("/").str[1:3].map(
    lambda parts: (parts[0], parts[1].rsplit("-", 1)[0])))
table["paper (D4RL)"] = [paper.TABLE1.get((r, k), (np.nan, np.nan))[0 if a == "rwdtp" else 1]
                         if a in ("rwdtp", "rcdtp") else np.nan
                         for r, k, a in zip(table["robot"], table["kind"], table["algorithm"])]
table["data (D4RL)"] = [datasets.loc[d, "score_d4rl"] for d in table["dataset_id"]]
shown = table.rename(columns={"score_std_over_fits": "sd", "score_sem": "se",
                              "score_d4rl_std_over_fits": "sd (D4RL)"})
for scale, values in (("our scale", ["score", "sd", "se"]), ("D4RL's scale", ["score_d4rl", "sd (D4RL)", "paper (D4RL)"])):
    print(f"Table 1 on {scale}:")
    display(shown.pivot_table(index=["robot", "kind"], columns="algorithm", values=values, sort=False).round(1))
print(f"test episodes per fit: {', '.join(map(str, test['episodes'].unique()))}; fits per cell: "
      f"{', '.join(map(str, sorted(table['fits'].unique())))}")
still_running = unfinished_note("table1-test", test)   # "" once the grid is complete
if still_running:
    display(Markdown(still_running))
"""),
code(r"""
table["data (ours)"] = [datasets.loc[d, "score"] for d in table["dataset_id"]]
shown["data (ours)"] = table["data (ours)"]
fig, axes = plt.subplots(2, 1, figsize=(13, 7), sharex=True)
order = [(r, k) for r in ROBOTS for k in KINDS]
x = np.arange(len(order))
for ax, (score, sd, data_mean, scale) in zip(axes, (("score", "sd", "data (ours)", "our scale"),
                                                     ("score_d4rl", "sd (D4RL)", "data (D4RL)", "D4RL's scale"))):
    for i, algorithm in enumerate(("rwdtp", "rcdtp", "dtp-bc")):
        rows = shown[shown["algorithm"] == algorithm].set_index(["robot", "kind"]).reindex(order)
        ax.bar(x + (i - 1) * 0.27, rows[score], 0.27, yerr=rows[sd], capsize=2, label=f"{algorithm} (ours)")
    data_rows = shown[shown["algorithm"] == "rwdtp"].set_index(["robot", "kind"]).reindex(order)
    ax.hlines(data_rows[data_mean], x - 0.4, x + 0.4, color="tab:red", zorder=3, label="the data's mean")
    ax.set(ylabel=f"normalized score,\n{scale}")
for algorithm, dx, colour in (("rwdtp", -0.27, "k"), ("rcdtp", 0.0, "grey")):   # the paper's, on D4RL's data
    paper_rows = shown[shown["algorithm"] == algorithm].set_index(["robot", "kind"]).reindex(order)
    axes[1].scatter(x + dx, paper_rows["paper (D4RL)"], marker="D", color=colour, zorder=3,
                    label=f"paper, {algorithm.upper()}")
axes[1].set_xticks(x, [f"{r}\n{k}" for r, k in order], fontsize=7)
axes[0].set_title("Table 1 on our data (bars: mean over the fits; error bars: sd over fits); "
                  "below, on D4RL's scale, beside the paper on D4RL's data")
for ax in axes:
    ax.legend(ncol=3, fontsize=7)
fig.tight_layout();
"""),
md(r"""
## Section 6 · The paper's claims on our data
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
cell = shown.set_index(["robot", "kind", "algorithm"])


def value(robot, kind, algorithm, column="score_d4rl"):
    return cell.loc[(robot, kind, algorithm), column]


def beats(robot, kind, a, b):
    # the gap of the two fit means against twice the standard error of that difference (sd over fits / sqrt(fits))
    cells = table.set_index(["robot", "kind", "algorithm"])
    return beyond_noise(cells.loc[(robot, kind, a)], cells.loc[(robot, kind, b)])


def verdict(robot, kind, a, b):
    fits = min(int(cell.loc[(robot, kind, x), "fits"]) for x in (a, b))
    return ("yes" if beats(robot, kind, a, b) else "no") if fits >= 2 else f"too few fits ({fits}) to say"


needed = [(r, k, a) for r in ROBOTS for k in KINDS for a in ("rwdtp", "rcdtp", "dtp-bc")]
running = unfinished("table1-test", test)   # cells with fewer fits than planned, absent ones included
missing = [c for c in needed if c not in cell.index or (f"dtp/{c[0]}/{c[1]}-v1", c[2]) in running]


def ready(robot, kind, *algorithms):
    return all((robot, kind, a) in cell.index and (robot, kind, a) not in missing for a in algorithms)


lines = []
for robot in ROBOTS:
    if not ready(robot, "medium-replay", "rwdtp", "rcdtp", "dtp-bc"):
        continue
    data_score = datasets.loc[f"dtp/{robot}/medium-replay-v1", "score_d4rl"]
    lines.append(f"- **{robot} medium-replay** (the paper: weighting finds a replay buffer's better episodes, and "
                 f"RWDTP scores far above the data): data {data_score:.1f}, DTP-BC {value(robot, 'medium-replay', 'dtp-bc'):.1f}, "
                 f"RWDTP {value(robot, 'medium-replay', 'rwdtp'):.1f}, RCDTP {value(robot, 'medium-replay', 'rcdtp'):.1f} "
                 f"(paper {paper.TABLE1[(robot, 'medium-replay')][0]:.1f} / {paper.TABLE1[(robot, 'medium-replay')][1]:.1f}); "
                 f"RWDTP above DTP-BC by more than twice the standard error of the difference of the fit means: "
                 f"{verdict(robot, 'medium-replay', 'rwdtp', 'dtp-bc')}; RWDTP above the data's mean: "
                 f"{'yes' if value(robot, 'medium-replay', 'rwdtp') > data_score else 'no'}.")
wme = ("walker2d", "medium-expert")
if ready(*wme, "rwdtp", "rcdtp"):
    lines.append(f"- **walker2d medium-expert, RCDTP against RWDTP** (the paper: {paper.TABLE1[wme][1]:.1f} against "
                 f"{paper.TABLE1[wme][0]:.1f}): ours {value(*wme, 'rcdtp'):.1f} against {value(*wme, 'rwdtp'):.1f}; "
                 f"RWDTP ahead by more than twice the standard error of the difference: {verdict(*wme, 'rwdtp', 'rcdtp')}.")
experts = [(r, k) for r in ROBOTS for k in ("expert", "medium-expert") if ready(r, k, "rwdtp")]
near = [f"{r} {k}" for r, k in experts if value(r, k, "rwdtp", "score") >= 90]
lines.append(f"- **Close to the demonstrator on expert and medium-expert data** (the paper: RWDTP near 100 on "
             f"D4RL's scale; here: RWDTP at 90 or more on our scale, 100 being our expert): {len(near)} of the "
             f"{len(experts)} cells" + (" (" + ", ".join(f"{name}: {value(*name.split(), 'rwdtp', 'score'):.1f} ours, "
                                                          f"{value(*name.split(), 'rwdtp'):.1f} D4RL's" for name in near)
                                        + ")" if near else "") + ".")
our_expert = demonstrators["expert, D4RL's scale"]
gaps = {robot: np.mean([value(robot, k, "rwdtp") - paper.TABLE1[(robot, k)][0] for k in KINDS if ready(robot, k, "rwdtp")])
        for robot in ROBOTS}
lines.append("- **Against the paper's numbers** (RWDTP, D4RL's scale, ours minus the paper's, mean over the four sets): "
             + ", ".join(f"{robot} {gap:+.1f} (our expert {our_expert[robot]:.1f})"
                         for robot, gap in gaps.items())
             + ".")
weak = [robot for robot in ROBOTS if our_expert[robot] < 95]
for robot in ROBOTS:
    if robot in weak:
        continue
    kind = min((k for k in KINDS if ready(robot, k, "rwdtp")),
               key=lambda k: value(robot, k, "rwdtp") - paper.TABLE1[(robot, k)][0])
    lines[-1] += (f" {robot.capitalize()}'s expert is as strong as D4RL's, so its gap comes from the sets: most "
                  f"of all {kind} ({value(robot, kind, 'rwdtp'):.1f} against {paper.TABLE1[(robot, kind)][0]:.1f}).")
if weak:
    lines[-1] += (f" The experts of {' and '.join(weak)} fall short of D4RL's, and every set built on them with them.")
display(Markdown("Each line reads means over the fits of each cell; D4RL's scale unless a line says otherwise:\n\n"
                 + "\n".join(lines)
                 + ("\n\nNot judged: cells with fewer fits in `results/table1_test.csv` than the grid plans: "
                    + ", ".join(f"{r} {k} {a}" for r, k, a in missing) + "." if missing else "")))
"""),
md(r"""
## How our data differ from D4RL's

| | D4RL `*-v2` | `dtp/<robot>/*-v1` (here) |
|---|---|---|
| demonstrator | SAC, trained to D4RL's expert level | SAC, trained here to the returns of Section 1 (its table gives each on D4RL's scale) |
| medium-replay | the replay buffer up to the medium checkpoint | the same, from our run: its size is where our run reached a third of its expert |
| sampling | the policy's own Gaussian | the same |
| references | D4RL's random and expert returns | ours (random policy, noise-free expert) *and* D4RL's, both reported |
| fits per cell | 5 training seeds | 3 fits: the data as stored and two bootstrap resamples of its episodes; 50 test episodes each |

## Takeaways
- D4RL's four datasets are four slices of one training run; with a SAC run of our own we made the same four.
- Always say which scale a score is on. Ours tells how close a policy comes to *our* expert, D4RL's how strong
  it is in absolute terms; compare with the paper only on D4RL's.
- RWDTP is a weighted regression: on a replay buffer the weights $\tilde R^{\,p}$ pick out the better episodes'
  actions, which is how a tree policy can score above the data it was fitted on (Section 6 says, per robot, whether
  it did here).
- Below the paper's numbers, look at the data first: a set can only be as strong as the demonstrator behind it,
  and Section 6 puts each robot's gap to the paper beside its expert's strength on D4RL's scale.
- A score means little without its protocol: settings chosen on validation episodes, several fits that differ by
  their data, a test block nobody looked at.

## Exercises

### Exercise 1 · A score on D4RL's scale, by hand

Write `d4rl_scale(robot, episode_return)`: the return on D4RL's scale, from D4RL's references for that robot
(`paper.D4RL_REFERENCES[robot]` = (random, expert)). The check tries it on each robot's expert return in
`demonstrators` and on returns it draws itself.
"""),
code(r"""
def check_d4rl(d4rl_scale):
    assert d4rl_scale is not None, "write d4rl_scale(robot, episode_return) first"
    draws = np.random.default_rng(7).uniform(-500, 12_000, size=5)
    for robot in ROBOTS:
        for episode_return in (demonstrators.loc[robot, "expert return"], *draws):
            expected = paper.d4rl_score(f"dtp/{robot}/expert-v1", [episode_return])[0]
            assert np.isclose(d4rl_scale(robot, episode_return), expected, atol=0.05), \
                f"{robot}, return {episode_return:.0f}: 100 (R - R_random) / (R_expert - R_random), D4RL's references"
    print("correct: " + ", ".join(f"{robot} expert {d4rl_scale(robot, demonstrators.loc[robot, 'expert return']):.1f}"
                                  for robot in ROBOTS) + " on D4RL's scale")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
d4rl_scale = None  # your function
check_d4rl(d4rl_scale)
"""),
code(r"""
# Worked solution
def d4rl_scale(robot, episode_return):
    low, high = paper.D4RL_REFERENCES[robot]
    return 100 * (episode_return - low) / (high - low)


check_d4rl(d4rl_scale)
""", hidden=True),
md(r"""
### Exercise 2 · How much data do the weights keep?

Compute the effective sample size $n_\text{eff} = (\sum w)^2 / \sum w^2$ of the RWDTP weights on hopper
medium-replay for $p = 1$ ($\gamma = 1$), as a fraction of the samples. **Think first:** more or less than for
$p = 4$?
"""),
code(r"""
def check_n_eff(fraction):
    assert fraction is not None, "set your_fraction first"
    w = rwdtp_weights(data.rewards, data.episode_starts, gamma=1.0, p=1.0)
    assert np.isclose(fraction, w.sum() ** 2 / (w ** 2).sum() / len(w)), "(sum w)^2 / sum(w^2) / samples"
    print(f"correct: p = 1 keeps {fraction:.0%} of the samples' worth, p = 4 {n_eff / len(data):.0%}")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
your_fraction = None  # your code
check_n_eff(your_fraction)
"""),
code(r"""
# Worked solution
w1 = rwdtp_weights(data.rewards, data.episode_starts, gamma=1.0, p=1.0)
check_n_eff(w1.sum() ** 2 / (w1 ** 2).sum() / len(w1))
""", hidden=True),
md(r"""
### Exercise 3 · The top 10 % of episodes

The datasets table gives `return_top10_mean`, the mean return of the best tenth of the episodes. Compute it for
hopper medium-replay from `data.episode_returns()`.
"""),
code(r"""
def check_top10(value):
    assert value is not None, "set your_top10 first"
    returns = np.sort(data.episode_returns())
    assert np.isclose(value, returns[-max(1, len(returns) // 10):].mean()), \
        "sort the returns, keep the last len // 10 (at least one), average them"
    print(f"correct: the best tenth of the episodes average {value:.1f}, the whole set "
          f"{data.episode_returns().mean():.1f}")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
your_top10 = None  # your code
check_top10(your_top10)
"""),
code(r"""
# Worked solution
returns = np.sort(data.episode_returns())
check_top10(returns[-max(1, len(returns) // 10):].mean())
""", hidden=True),
md(r"""
## Questions
1. What separates D4RL's four datasets of one robot, and which should return weighting help most?
2. Why does 100 on our scale not mean 100 on D4RL's, and which scale compares with the paper?
3. Why must RCDTP's start target come from the data alone?
4. Why do three fits that differ by their data say more than three evaluations of one fit?

**Next:** [03 · Adroit](03_adroit.ipynb).
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
print(f"this run took {(time.perf_counter() - lesson_start) / 60:.1f} min")
"""),
]
write(sys.argv[1] if len(sys.argv) > 1 else str(Path(__file__).resolve().parents[2] / "notebooks") + "/" + "02_mujoco_locomotion.ipynb", cells)
