import sys; from pathlib import Path; sys.path.insert(0, str(Path(__file__).resolve().parent))
from nbbuild import md, code, write

cells = [
md(r"""
# 06 · A pybullet racecar: one training track, zero-shot on three others

**You need:** [01 · CartPole and Pendulum](01_cartpole_pendulum.ipynb). **Run time:** about 3 minutes in full mode
on a 2-core CPU with its dataset on disk, and about a minute more to make the dataset on first use (quick mode
under a minute); the last cell prints this run's.
**Next:** [07 · Drone](07_drone.ipynb). Terms: [glossary](glossary.md). Scores and their ±:
[how to read our numbers](reading_our_numbers.md).

**What you will learn**
- how a small racing environment is built on pybullet: a procedural centreline, two walls as **one triangle
  mesh**, a 100-beam lidar from `rayTestBatch`, and a reward that is the **fraction of a lap gained**;
- why a tree policy trained on one track can drive tracks it has never seen: it maps *what the lidar sees* to
  steering, not *where the car is*;
- to choose RCDTP's start target on validation episodes, from the data's own returns;
- how the trees compare with a Decision Transformer trained until its validation score stopped improving (at
  most 20 minutes), on 50 test episodes per track and three fits per policy (a grid that runs outside this
  lesson).
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
import time

from dtp_course.config import quick_mode

lesson_start = time.perf_counter()
print("mode:", "quick (DTP_QUICK=1: 10 episodes of data, 50 trees, 1-2 episodes per evaluation)" if quick_mode()
      else "full")
"""),
md(r"""
## Setup
The environment, the tracks and the demonstrator come from `dtp_course`; so do the two tree policies and the
evaluation. The Decision Transformer (d3rlpy) appears only through the stored grid `results/racecar_test.csv` in Section 7.
"""),
code(r"""
import json
from functools import partial

import gymnasium as gym
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from IPython.display import Markdown, display

from dtp_course import RCDTP, RWDTP, evaluate, load_dataset, plots
from dtp_course.config import REPO_ROOT, pick
from dtp_course.demonstrators.racecar import GapPursuit
from dtp_course.envs import RACECAR_ID
from dtp_course.envs.rollouts import record_episode
from dtp_course.envs.tracks import TRACK_NAMES, TRAIN_TRACK, make_track
from dtp_course.experiments.grid import BLOCKS, start_target
from dtp_course.experiments.settings import RACECAR
from dtp_course.policies import rcdtp_features
from dtp_course.returns import episode_timesteps, returns_to_go

VALIDATION_SEED, TEST_SEED = BLOCKS["validation"][0], BLOCKS["test"][0]  # disjoint blocks of env seeds
VALIDATION_EPISODES, TEST_EPISODES = pick(10, 2), pick(10, 1)            # live; the grid uses 20 and 50
"""),
md(r"""
## Section 1 · The tracks

racecar_gym cannot be installed in the course's offline environment, so `dtp/Racecar-v0` is our own small environment on pybullet. A track is a
closed centreline sampled every 5 cm; the walls sit 1 m to either side. The **training track** is the kidney:
one concave side gives it right turns as well as left ones. The three **test tracks** have other shapes: a
stadium oval (long straights, left turns only), an L-shaped circuit (sharp 90° corners, one of them a right
turn) and a wavy circle (five S-bends per lap).
"""),
code(r"""
# NBVAL_CHECK_OUTPUT
tracks = {name: make_track(name) for name in TRACK_NAMES}
for track in tracks.values():
    print(track)
"""),
code(r"""
fig, axes = plt.subplots(1, 4, figsize=(16, 4))
for ax, track in zip(axes, tracks.values()):
    for wall in (track.left_wall, track.right_wall):
        ax.fill(*wall.T, fill=False, color="k", linewidth=1)
    ax.plot(*track.centreline.T, ":", color="grey", linewidth=0.8)
    ax.plot(*track.centreline[0], "o", color="tab:red")
    role = "training" if track.name == TRAIN_TRACK else "test"
    ax.set(title=f"{track.name} ({role}, {track.length:.0f} m)", xlabel="x (m)", ylabel="y (m)", aspect="equal")
fig.suptitle("The four tracks from above (red dot: arc length 0; the car drives counter-clockwise)");
"""),
md(r"""
Both walls of a track are **one** static triangle mesh: every centreline sample gives a bottom and a top vertex
on each wall, and two triangles join each sample to the next. One mesh is one pybullet body, so a contact test
and 100 lidar rays each query a single bounding-volume tree instead of hundreds of boxes.
"""),
code(r"""
# NBVAL_CHECK_OUTPUT
vertices, indices = tracks[TRAIN_TRACK].wall_mesh()
print("vertices", vertices.shape, "triangles", len(indices) // 3)
"""),
md(r"""
## Section 2 · The environment

The observation is 100 lidar distances in metres (270°, right to left, 10 m range) plus the forward speed; the
action is `[steering, motor]` in $[-1, 1]^2$. The reward is the arc length $\Delta s_t$ the car gains along the
centreline in one step, divided by the lap length $L$,

$$r_t = \frac{\Delta s_t}{L}, \qquad \sum_t r_t = \text{laps driven},$$

so one lap is a return of 1. Touching a wall ends the episode; otherwise it is cut after 500 steps (25 s at
20 Hz). Each `reset` rebuilds the world from the seed (a random start point on the lap), so episodes are
reproducible.
"""),
code(r"""
env = gym.make(RACECAR_ID)
observation, info = env.reset(seed=0)
print("observation", observation.shape, "action", env.action_space)
print(f"nearest wall {observation[:100].min():.2f} m, straight ahead {observation[50]:.2f} m, "
      f"speed {observation[100]:.2f} m/s")
"""),
md(r"""
Every dataset step and every evaluation step is one `step`, so its cost sets the lesson's run time. We time the
demonstrator for 2000 steps, in CPU seconds (one core) and wall-clock seconds (longer when other jobs share the
machine).
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
demonstrator = GapPursuit()
cpu_start, wall_start, steps = time.process_time(), time.perf_counter(), 0
observation, _ = env.reset(seed=1)
while steps < 2000:
    observation, reward, terminated, truncated, _ = env.step(demonstrator(observation))
    steps += 1
    if terminated or truncated:
        observation, _ = env.reset(seed=steps)
env.close()
print(f"{steps / (time.process_time() - cpu_start):.0f} steps per CPU second, "
      f"{steps / (time.perf_counter() - wall_start):.0f} steps per wall-clock second")
"""),
md(r"""
## Section 3 · The data

The demonstrator, `GapPursuit`, sees only the observation: it steers by the pure-pursuit law towards the
farthest free point in the forward lidar sector, keeps away from the nearer wall, and slows down when the way
ahead is short. Noise-free it drives every track. The dataset `dtp/racecar/train-track-v0` holds 100 episodes
of it (quick mode: 10) **on the training track only**, with Gaussian action noise whose standard deviation is
drawn per episode in [0.1, 0.7], so some episodes are clean laps and some end in a wall.

**Think first:** the noisier episodes crash. Should a policy learned from these data weigh them less, and how
would RWDTP and RCDTP each do that?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
data = load_dataset("dtp/racecar/train-track-v0")
episode_returns = data.episode_returns()
ends = np.append(data.episode_starts[1:], True)
crashed = data.terminations[ends]
print(data)
print(f"{len(episode_returns)} episodes, {crashed.mean():.0%} end in a wall; laps per episode "
      f"{episode_returns.min():.2f} to {episode_returns.max():.2f}, mean {episode_returns.mean():.2f}")
print(f"references: random policy {data.ref_min_score:.3f} laps (score 0), "
      f"noise-free demonstrator {data.ref_max_score:.3f} laps (score 100), both on the training track")
plots.episode_returns(data, title="Training-track data: laps per episode (the return)");
"""),
md(r"""
## Section 4 · RCDTP: the features and one fit

RCDTP conditions on what is left to achieve. Its features are the observation, the **return-to-go**
$\hat R_t = \sum_{k \ge t} r_k$ (laps still to drive in that episode) and the **timestep** $t$; its target is the
action:

$$\pi(s_t, \hat R_t, t) \approx a_t .$$

At run time the target starts at a chosen return $\hat R_0$ and falls by each step's reward. The features, as the
policy builds them:
"""),
code(r"""
rtg = returns_to_go(data.rewards, data.episode_starts)
timesteps = episode_timesteps(data.episode_starts)
features = rcdtp_features(data.observations, rtg, timesteps)
# the same in plain numpy: the first episode's return-to-go is its rewards summed from the end, and the features
# are the observation with the return-to-go and the timestep appended as two more columns
length = int(np.flatnonzero(np.append(data.episode_starts[1:], True))[0]) + 1
assert np.allclose(np.cumsum(data.rewards[:length][::-1])[::-1], rtg[:length])
assert np.array_equal(np.column_stack([data.observations, rtg, timesteps]).astype(np.float32), features)
print("features", features.shape, "= 100 lidar + speed + return-to-go + timestep")
print("first episode: return-to-go", rtg[:3].round(3), "... timesteps", timesteps[:3])
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
rcdtp_settings = RACECAR.tree("rcdtp") | {"n_estimators": pick(RACECAR.rcdtp["n_estimators"], 50)}
rwdtp_settings = RACECAR.tree("rwdtp")
print("RCDTP settings:", rcdtp_settings)
rcdtp = RCDTP(**rcdtp_settings, seed=0, verbose=False).fit(data)
print(f"RCDTP fitted in {rcdtp.fit_time_:.1f} s")
"""),
md(r"""
## Section 5 · Choosing the start target on validation episodes

Which $\hat R_0$ should the car ask for? Only the data may decide, not a reference score: we try quantiles of the
data's episode returns, $q_{50}$, $q_{90}$, $q_{100}$ (the best episode) and $q_{100}$ plus 10 % of the returns'
range, each on the **validation** block of env seeds on the training track. The test block, which reports the
result, is never looked at here.

**Think first:** asking for more than the best episode ever drove, can that help?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
rules = ("q50", "q90", "q100", "q100+10")
validation = []
for rule in rules:
    target = start_target(data, rule)
    result = evaluate(rcdtp, data, episodes=VALIDATION_EPISODES, seed=VALIDATION_SEED, target_return=target,
                      progress=False)
    validation.append({"rule": rule, "start target (laps)": target, "laps": result.mean_return,
                       "± se": result.return_sem, "crashes": float(np.mean(result.lengths < 500))})
validation = pd.DataFrame(validation)
chosen_rule = validation.loc[validation["laps"].idxmax(), "rule"]
print(f"chosen on {VALIDATION_EPISODES} validation episodes: {chosen_rule}")
validation.round(3)
"""),
md(r"""
## Section 6 · Zero-shot on every track, live

`gym.make(RACECAR_ID, track=name)` keeps the environment and swaps the track, so `evaluate` runs the same
policies on each. None of them has seen any track but the kidney. Beside RCDTP (at the chosen target) we run
**DTP-BC** (RWDTP with $p = 0$: every sample weighs the same, on RWDTP's trees, printed below), and the
noise-free demonstrator. This live run uses a small test block; Section 7 reads the full one.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
print("DTP-BC settings:", rwdtp_settings | {"p": 0.0})
dtp_bc = RWDTP(**(rwdtp_settings | {"p": 0.0}), seed=0, verbose=False).fit(data)
live = []
for name in TRACK_NAMES:
    make_env = partial(gym.make, RACECAR_ID, track=name)
    for label, policy, target in (("RCDTP", rcdtp, start_target(data, chosen_rule)), ("DTP-BC", dtp_bc, None)):
        result = evaluate(policy, make_env, episodes=TEST_EPISODES, seed=TEST_SEED, target_return=target,
                          progress=False)
        live += [{"track": name, "policy": label, "laps": laps, "crashed": length < 500}
                 for laps, length in zip(result.returns, result.lengths)]
    env = make_env()
    for seed in range(TEST_SEED, TEST_SEED + TEST_EPISODES):
        drive = record_episode(GapPursuit(), env, seed=seed)
        live.append({"track": name, "policy": "demonstrator", "laps": drive["rewards"].sum(),
                     "crashed": drive["terminated"]})
    env.close()
live = pd.DataFrame(live)
live_table = live.groupby(["track", "policy"], sort=False).agg(laps=("laps", "mean"), crash_rate=("crashed", "mean"))
live_table.unstack("policy").round(2)
"""),
md(r"""
## Section 7 · The full comparison: three fits, 50 test episodes per track, and a Decision Transformer

`dtp-course reproduce racecar-validation` chose RWDTP's $p$ and RCDTP's start-target rule on 20 validation
episodes of the training track (Section 5 chose on fewer, live); `dtp-course reproduce racecar-test --seeds 0 1 2` then fitted
each policy on three data (fit 0: the dataset as stored; fits 1 and 2: bootstrap resamples of its episodes) and
drove each fit for 50 test episodes on every track. The Decision Transformer (d3rlpy, at its paper's size)
trained on the same data until its validation score stopped improving for 5 checks or 20 minutes had passed.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
validation_grid = pd.read_csv(REPO_ROOT / "results" / "racecar_validation.csv")
grid = pd.read_csv(REPO_ROOT / "results" / "racecar_test.csv")
chosen = {algorithm: rows.loc[rows["score"].idxmax()] for algorithm, rows in validation_grid.groupby("algorithm")}
print("chosen on validation: RWDTP p =", json.loads(chosen["rwdtp"]["settings"])["p"],
      "| RCDTP start target", json.loads(chosen["rcdtp"]["key"])["target"])
summary = grid.groupby(["track", "algorithm"], sort=False).agg(
    laps=("return_mean", "mean"), sd_over_fits=("return_mean", "std"), fits=("fit", "nunique"),
    episodes_per_fit=("episodes", "first"), crash_rate=("early_end_rate", "mean"), score=("score", "mean"))
summary["laps_se"] = summary["sd_over_fits"] / np.sqrt(summary["fits"])   # in laps, like laps and sd_over_fits
summary.round(3)
"""),
md(r"""
`laps` is the mean over fits of each fit's mean over its test episodes; `sd_over_fits` is the standard deviation
of those fit means (training variance and evaluation noise together), and `laps_se` is that divided by
$\sqrt{\text{fits}}$, in laps (not in score points). `score` puts laps on the training track's scale (0 = random policy, 100 = the noise-free
demonstrator on the kidney), so above 100 means more laps than the demonstrator drove there.
"""),
code(r"""
fig, ax = plt.subplots(figsize=(10, 4))
order = ["rwdtp", "rcdtp", "dtp-bc", "dt"]
shown = summary.reset_index()
width = 0.2
for i, algorithm in enumerate([a for a in order if a in set(shown["algorithm"])]):
    rows = shown[shown["algorithm"] == algorithm].set_index("track").reindex(TRACK_NAMES)
    ax.bar(np.arange(len(TRACK_NAMES)) + (i - 1.5) * width, rows["laps"], width, yerr=rows["laps_se"], capsize=3,
           label=algorithm)
ax.set_xticks(np.arange(len(TRACK_NAMES)), [f"{t}\n({'training' if t == TRAIN_TRACK else 'zero-shot'})" for t in TRACK_NAMES])
ax.set(ylabel="laps in 25 s (test episodes)",
       title="Mean over fits of 50 test episodes each; error bars: ± one standard error over fits")
ax.legend(ncol=4, fontsize=8);
"""),
md(r"""
What the Decision Transformer's training bought, beside the trees: its validation score (5 episodes of the
validation block on the training track) against training seconds, and each tree policy's validation score
against its fit seconds. The time axis is logarithmic.
"""),
code(r"""
fig, ax = plt.subplots(figsize=(7, 4))
dt_rows = grid[(grid["algorithm"] == "dt") & (grid["track"] == TRAIN_TRACK)]
for _, row in dt_rows.iterrows():
    curve = pd.DataFrame(json.loads(row["curve"]))
    ax.plot(curve["train_seconds"], curve["score"], marker=".", label=f"DT, fit {row['fit']}")
for algorithm, marker in (("rwdtp", "s"), ("rcdtp", "D")):
    row = chosen[algorithm]
    ax.scatter(row["fit_seconds"], row["score"], marker=marker, s=60, zorder=3, label=f"{algorithm} (chosen setting)")
ax.set_xscale("log")
ax.set(xlabel="training seconds (log scale)", ylabel="validation score (training track)",
       title="Score against training time, validation episodes")
ax.legend(fontsize=8);
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
laps = summary["laps"].unstack("algorithm")
se = summary["laps_se"].unstack("algorithm")
unseen = [t for t in TRACK_NAMES if t != TRAIN_TRACK]


def verdict(a, b, track):
    gap, noise = laps.loc[track, a] - laps.loc[track, b], 2 * np.hypot(se.loc[track, a], se.loc[track, b])
    return "ahead" if gap > noise else "behind" if gap < -noise else "level"


if "dt" in laps and not laps["dt"].isna().any():
    dt_record = dt_rows.iloc[0]
    verdicts = {t: verdict("rcdtp", "dt", t) for t in unseen}
    fits = {a: int(summary.loc[(TRAIN_TRACK, a), "fits"]) for a in ("rcdtp", "dt")}
    display(Markdown(
        f"**RCDTP against the Decision Transformer, zero-shot.** Over {fits['rcdtp']} fits of RCDTP and "
        f"{fits['dt']} of DT, RCDTP drives "
        + ", ".join(f"{laps.loc[t, 'rcdtp']:.3f} ± {se.loc[t, 'rcdtp']:.3f} laps on the {t} (DT "
                    f"{laps.loc[t, 'dt']:.3f} ± {se.loc[t, 'dt']:.3f}: RCDTP {verdicts[t]})" for t in unseen)
        + f". 'Ahead' or 'behind' means by more than two standard errors of the difference (over "
        f"{min(fits.values())} fits: a rough guide). The DT trained for "
        f"{dt_rows['gradient_steps'].mean():,.0f} gradient steps in {dt_rows['fit_seconds'].mean():,.0f} s on average "
        f"(stopped by: {', '.join(sorted(set(dt_rows['stopped'])))}); RCDTP's fits took "
        f"{grid[grid.algorithm == 'rcdtp']['fit_seconds'].mean():.0f} s. The paper reports RCDTP ahead of DT on "
        f"unseen racecar_gym tracks, in words and plots, without a table of scores to set beside these."))
else:
    display(Markdown("The stored grid has no complete Decision Transformer rows yet: run "
                     "`dtp-course reproduce racecar-test --seeds 0 1 2` to finish it."))
"""),
md(r"""
## Section 8 · Where the car goes

One RCDTP episode per track (the first test seed), its path drawn over the walls (colour: time). A crash shows as
a path that ends at a wall. A car can also stall short of a wall and crawl until the 25 s run out (the title then
says "stalled": it moved less than 0.5 m in its last 5 s, where a driving car covers about 10 m); the crash rate,
which counts episodes shorter than 500 steps, does not count those.
"""),
code(r"""
fig, axes = plt.subplots(1, 4, figsize=(16, 4))
for ax, name in zip(axes, TRACK_NAMES):
    track = tracks[name]
    env = gym.make(RACECAR_ID, track=name)
    drive = record_episode(rcdtp, env, seed=TEST_SEED, target_return=start_target(data, chosen_rule), track_pose=True)
    env.close()
    for wall in (track.left_wall, track.right_wall):
        ax.fill(*wall.T, fill=False, color="k", linewidth=1)
    x, y = drive["poses"][:, 0], drive["poses"][:, 1]
    points = ax.scatter(x, y, c=np.arange(len(x)) / 20, s=2, cmap="viridis", vmin=0, vmax=25)   # 20 steps per s
    stalled = not drive["terminated"] and np.hypot(x[-1] - x[-100], y[-1] - y[-100]) < 0.5  # < 0.1 m/s at the end
    ax.set(title=f"{name}: {drive['rewards'].sum():.2f} laps"
           + (" (crash)" if drive["terminated"] else " (stalled)" if stalled else ""),
           xlabel="x (m)", ylabel="y (m)", aspect="equal")
fig.colorbar(points, ax=axes, label="time (s)")
fig.suptitle("RCDTP's path on each track (trained on the kidney only)");
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
if "dt" in laps and not laps["dt"].isna().any():
    leader = laps.idxmax(axis=1)                       # per track: the policy with the most laps
    dt_first = [t for t in TRACK_NAMES if leader[t] == "dt"]
    speed_up = dt_rows["fit_seconds"].mean() / grid[grid.algorithm == "rcdtp"]["fit_seconds"].mean()
    if len(dt_first) == len(TRACK_NAMES):
        race = ("Here the Decision Transformer drove more laps than every tree policy on every track, the unseen "
                "ones included (Section 7): unlike the paper, which reports RCDTP ahead on unseen tracks (in words, "
                "without scores on tracks like ours)")
    elif dt_first:
        race = (f"The Decision Transformer drove the most laps on {', '.join(dt_first)}, a tree policy on the "
                f"other tracks (Section 7)")
    else:
        race = "A tree policy drove the most laps on every track (Section 7), as the paper found on unseen tracks"
    race += f". The DT trained about {speed_up:.0f} times longer than an RCDTP fit took."
else:
    race = "The Decision Transformer's comparison waits for the full grid (Section 7)."
hardest = laps.loc[unseen, "rcdtp"].idxmin()            # the unseen track RCDTP did worst on
display(Markdown("\n".join([
    "## Takeaways",
    "- A racing environment needs little: a centreline, one wall mesh, a batch of rays and an arc-length "
    "projection.",
    "- The observation is *egocentric* (distances the lidar sees, the car's own speed), so what the trees learned "
    "on the kidney (\"steer away from the nearer wall, towards the open gap\") still applies on shapes they never "
    f"saw. It costs the most on the {hardest} track, where RCDTP drove its fewest laps of the unseen tracks "
    f"({laps.loc[hardest, 'rcdtp']:.2f}, against {laps.loc[TRAIN_TRACK, 'rcdtp']:.2f} on the kidney; Section 7).",
    "- The start target is a setting like any other: choose it on validation episodes from the data's returns.",
    f"- {race}",
    "- Compare learners at the budgets they need: Section 7's plot shows what each second of training bought, and "
    "three fits per policy show how much of a difference is the data rather than the method."])))
"""),
md(r"""
## Exercises

### Exercise 1 · A start target from the data

Compute the 90 % quantile of the data's episode returns by hand (`np.quantile`), which is what the rule `"q90"`
asks for.
"""),
code(r"""
def check_q90(value):
    assert value is not None, "set your_q90 first"
    assert np.isclose(value, start_target(data, "q90")), "the 0.9 quantile of data.episode_returns()"
    print(f"correct: q90 = {value:.3f} laps, against the best episode's {episode_returns.max():.3f}")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
your_q90 = None  # your code
check_q90(your_q90)
"""),
code(r"""
# Worked solution
check_q90(float(np.quantile(data.episode_returns(), 0.9)))
""", hidden=True),
md(r"""
### Exercise 2 · The crash rate from episode lengths

`evaluate` returns each episode's length. An episode shorter than 500 steps ended in a wall. Write
`crash_rate(result)` and apply it to RCDTP on the L-shape (the live test block, at the chosen start target).
"""),
code(r"""
def check_crash_rate(crash_rate):
    lshape = evaluate(rcdtp, partial(gym.make, RACECAR_ID, track="lshape"), episodes=TEST_EPISODES, seed=TEST_SEED,
                      target_return=start_target(data, chosen_rule), progress=False)
    value = crash_rate(lshape)
    assert value is not None, "return a fraction"
    assert np.isclose(value, live_table.loc[("lshape", "RCDTP"), "crash_rate"]), \
        "the fraction of episodes with length < 500"
    from types import SimpleNamespace
    assert np.isclose(crash_rate(SimpleNamespace(lengths=np.array([500, 120, 500, 499]))), 0.5), "check: 2 of 4 crash"
    print(f"correct: RCDTP crashes in {value:.0%} of the L-shape's live test episodes")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
def crash_rate(result):
    raise NotImplementedError("Exercise 2: the fraction of result.lengths below 500")

check_crash_rate(crash_rate)
"""),
code(r"""
# Worked solution
def crash_rate(result):
    return float(np.mean(np.asarray(result.lengths) < 500))

check_crash_rate(crash_rate)
""", hidden=True),
md(r"""
### Exercise 3 · Does weighting by return transfer too?

Fit RWDTP with the settings chosen in the stored validation grid (`results/racecar_validation.csv`) and drive it on the wavy circle (the live
test block). Return its mean laps. **Think first:** RWDTP and RCDTP use the same lidar features; which one would
you expect to lose more off the training track, and why?
"""),
code(r"""
def check_rwdtp_laps(laps):
    assert laps is not None, "return the mean laps"
    p = json.loads(chosen["rwdtp"]["settings"])["p"]
    reference = evaluate(RWDTP(**(rwdtp_settings | {"p": p}), seed=0, verbose=False).fit(data),
                         partial(gym.make, RACECAR_ID, track="wavy"), episodes=TEST_EPISODES, seed=TEST_SEED,
                         progress=False).mean_return
    assert np.isclose(laps, reference, atol=0.02), \
        f"RWDTP (seed 0) with the chosen p = {p}, on the wavy circle, the live test block: mean laps"
    print(f"RWDTP drove {laps:.2f} laps on the wavy circle; RCDTP and DTP-BC drove "
          f"{live_table.loc[('wavy', 'RCDTP'), 'laps']:.2f} and {live_table.loc[('wavy', 'DTP-BC'), 'laps']:.2f}")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
def rwdtp_laps_on(track):
    raise NotImplementedError("Exercise 3: fit RWDTP with the chosen p, evaluate it on `track`")

check_rwdtp_laps(rwdtp_laps_on("wavy"))
"""),
code(r"""
# Worked solution
def rwdtp_laps_on(track):
    p = json.loads(chosen["rwdtp"]["settings"])["p"]
    policy = RWDTP(**(rwdtp_settings | {"p": p}), seed=0, verbose=False).fit(data)
    return evaluate(policy, partial(gym.make, RACECAR_ID, track=track), episodes=TEST_EPISODES, seed=TEST_SEED,
                    progress=False).mean_return

check_rwdtp_laps(rwdtp_laps_on("wavy"))
""", hidden=True),
md(r"""
## Questions
1. Why does an egocentric lidar observation let a policy trained on one track drive others?
2. Why is the start target chosen on validation episodes and not on the test block?
3. What does a Decision Transformer's training budget have to be before a comparison with the trees is fair?
4. Which track features would you expect to break zero-shot transfer, and how would you change the data to fix it?

**Next:** [07 · Drone](07_drone.ipynb).
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
print(f"this run took {(time.perf_counter() - lesson_start) / 60:.1f} min")
"""),
]
write(sys.argv[1] if len(sys.argv) > 1 else str(Path(__file__).resolve().parents[2] / "notebooks") + "/" + "06_racecar.ipynb", cells)
