import sys; from pathlib import Path; sys.path.insert(0, str(Path(__file__).resolve().parent))
from nbbuild import md, code, write

cells = [
md(r"""
# 07 · A pybullet drone: hover at z = 1, then anywhere, without retraining

**You need:** [01 · CartPole and Pendulum](01_cartpole_pendulum.ipynb). **Run time:** about 1 minute (full, with
making the dataset on first use; quick mode under a minute), on a 2-core CPU; the last cell prints this run's. **Next:** [08 · Delayed rewards](08_delayed_rewards.ipynb). Terms: [glossary](glossary.md).
Scores and their ±: [how to read our numbers](reading_our_numbers.md).

**What you will learn**
- how a hover task after gym-pybullet-drones' `HoverAviary` is built on pybullet: a Crazyflie-sized body, four
  rotor forces $F = K_F\,\omega^2$ applied at 240 Hz, one shared motor command at 30 Hz;
- how a **goal-conditioned observation** ($z^\ast - z$ in place of $z$) lets a policy trained at one target
  fly to others: the paper's drone experiment;
- what return weights can and cannot do when the reward is nearly flat.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
import time

from dtp_course.config import quick_mode

lesson_start = time.perf_counter()
print("mode:", "quick (DTP_QUICK=1: 30 flights of data, 2 test flights per target)" if quick_mode() else "full")
"""),
md(r"""
## Setup
"""),
code(r"""
import gymnasium as gym
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from IPython.display import Markdown, display

from dtp_course import OfflineDataset, RWDTP, load_dataset
from dtp_course.config import pick
from dtp_course.demonstrators.drone import HoverPD
from dtp_course.envs import HOVER_GOAL_ID, HOVER_ID
from dtp_course.envs.drone import CONTROL_HZ, HOVER_RPM, KF, MASS
from dtp_course.envs.rollouts import record_episode
from dtp_course.experiments.grid import BLOCKS
from dtp_course.policies import rwdtp_weights
from dtp_course.returns import discounted_returns

TEST_SEED, TEST_FLIGHTS = BLOCKS["test"][0], pick(50, 2)   # the test block: env seeds TEST_SEED, TEST_SEED + 1, ...
"""),
md(r"""
## Section 1 · The hover environment

gym-pybullet-drones cannot be installed in the course's offline environment, so `dtp/Hover-v0` rebuilds its `HoverAviary` with the numbers of
the Crazyflie 2.x: mass 0.027 kg, thrust $F = K_F\,\omega^2$ per rotor with $K_F = 3.16 \times 10^{-10}$
N/rpm². The hover speed $\omega_h$ is where four rotors carry the weight, $4 K_F \omega_h^2 = m g$; the action
$a \in [-1, 1]$ sets all four rotors to $\omega = \omega_h (1 + 0.05\,a)$, so full throttle gives about 10 % more
thrust than the weight (about +1 m/s²).
"""),
code(r"""
# NBVAL_CHECK_OUTPUT
print(f"hover: {HOVER_RPM:.0f} rpm; thrust at hover {4 * KF * HOVER_RPM**2 * 1e3:.1f} mN = weight {MASS * 9.8 * 1e3:.1f} mN")
"""),
code(r"""
env = gym.make(HOVER_ID)
observation, info = env.reset(seed=0)
print("observation", observation.shape, "= position, roll/pitch/yaw, velocity, angular velocity, 15 past actions")
print("start height %.4f m" % info["z"])
env.close()
"""),
md(r"""
The reward is HoverAviary's

$$r_t = \max\bigl(0,\; 2 - \lVert p^\ast - p_t \rVert^4\bigr),$$

with $p^\ast$ the target position. **Think first:** how much less does a step 30 cm from the target earn than a
step on it?
"""),
code(r"""
distance = np.linspace(0, 1.3, 200)
fig, ax = plt.subplots(figsize=(5, 3))
ax.plot(distance, np.maximum(0, 2 - distance**4))
ax.set(xlabel="distance to the target (m)", ylabel="reward per step", title="Hover reward: flat near the target")
ax.grid(alpha=0.3);
print(f"30 cm away: {2 - 0.3**4:.4f} of 2 points per step; 50 cm away: {2 - 0.5**4:.4f}")
"""),
md(r"""
Speed: 8 physics steps per action (240 Hz / 30 Hz). We time the expert PD controller for 1000 steps.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
goal_env = gym.make(HOVER_GOAL_ID)
expert = HoverPD()
cpu_start, wall_start = time.process_time(), time.perf_counter()
observation, _ = goal_env.reset(seed=0)
for step in range(1000):
    observation, reward, terminated, truncated, _ = goal_env.step(expert(observation))
    if terminated or truncated:
        observation, _ = goal_env.reset(seed=step)
goal_env.close()
print(f"{1000 / (time.process_time() - cpu_start):.0f} steps per CPU second, "
      f"{1000 / (time.perf_counter() - wall_start):.0f} per wall-clock second")
"""),
md(r"""
## Section 2 · The goal-conditioned observation

`dtp/HoverGoal-v0` is the same drone whose observation holds $z^\ast - z$ in place of $z$ (entry 2); the reward
uses the same target. Reset from the same seed at two targets, the drone starts at the same height and entry 2
differs by exactly the change of target (printed below): the target is now *in the observation*, so changing it
needs no retraining.
"""),
code(r"""
for z_target in (1.0, 0.6):
    goal_env = gym.make(HOVER_GOAL_ID, z_target=z_target)
    observation, info = goal_env.reset(seed=0)
    goal_env.close()
    print(f"z_target {z_target}: z = {info['z']:.4f} m, observation[2] = z_target - z = {observation[2]:.4f}")
"""),
md(r"""
## Section 3 · The data

`dtp/drone/hover-v0` holds flights at $z^\ast = 1$ m of a PD controller on the height,
$a = k_p (z^\ast - z) - k_d\, v_z$, detuned: the gains are drawn per flight ($k_p \in [0.3, 1.5]$,
$k_d \in [0, 0.8]$; the expert uses 2.0 and 1.6) and Gaussian action noise of std 0.3 is added. Weak damping
overshoots, weak gain creeps up slowly.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
data = load_dataset("dtp/drone/hover-v0")
returns = data.episode_returns()
print(data)
print(f"returns {returns.min():.1f} to {returns.max():.1f} (mean {returns.mean():.1f}); "
      f"references: random {data.ref_min_score:.1f}, expert PD {data.ref_max_score:.1f}")
"""),
code(r"""
starts = np.flatnonzero(data.episode_starts)
fig, ax = plt.subplots(figsize=(7, 3.5))
for start in starts[:8]:
    z = 1.0 - data.observations[start:start + 240, 2]  # the observation holds 1 - z
    ax.plot(np.arange(len(z)) / CONTROL_HZ, z, linewidth=1)
ax.axhline(1.0, color="k", linestyle="--", label="target")
ax.set(xlabel="time (s)", ylabel="height z (m)", title="Eight demonstration flights: slow climbs and overshoots")
ax.legend();
"""),
md(r"""
## Section 4 · RWDTP: return weights and one fit

Each sample gets the weight $w_n = \tilde R_n^{\,p}$, the min-max scaled discounted return from that step on
($\gamma = 0.99$), with $p = 4$ as for locomotion. The effective sample size
$n_\text{eff} = (\sum w)^2 / \sum w^2$ shows how much of the data that leaves. DTP-BC ($p = 0$) is the baseline.

**Think first:** a flight lasts 240 steps and $\gamma = 0.99$ looks about 100 steps ahead. Which differ more: the
returns of two flights at the same moment, or the returns of one flight early and late?
"""),
code(r"""
settings = dict(gamma=0.99, n_estimators=100, max_depth=8, seed=0)
print("settings:", settings, "| RWDTP p = 4, DTP-BC p = 0")
R = discounted_returns(data.rewards, data.episode_starts, gamma=settings["gamma"])   # reward ahead, discounted
for p in (0.0, 4.0):
    weights = rwdtp_weights(data.rewards, data.episode_starts, gamma=settings["gamma"], p=p)
    assert np.allclose(((R - R.min()) / (R.max() - R.min())) ** p, weights), "the key step, in plain numpy"
    n_eff = weights.sum() ** 2 / (weights ** 2).sum()
    print(f"p = {p:.0f}: weights median {np.median(weights):.3f}, effective sample size {n_eff:,.0f} of {len(weights):,}")
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
weights = rwdtp_weights(data.rewards, data.episode_starts, gamma=settings["gamma"], p=4.0)
second = data.timesteps // CONTROL_HZ                      # the second of the flight each step falls in
by_step = pd.Series(weights).groupby(data.timesteps).transform("mean").to_numpy()
explained = 1 - np.var(weights - by_step) / np.var(weights)  # share of the weights' variance the time explains
last_share = weights[second == second.max()].sum() / weights.sum()

fig, ax = plt.subplots(figsize=(6, 3))
pd.Series(weights).groupby(second).mean().plot.bar(ax=ax, color="tab:blue")
ax.set(xlabel="second of the flight", ylabel="mean weight (p = 4)", title="RWDTP weights by time in the flight")
plt.show()
display(Markdown(
    f"The step's time in the flight explains **{explained:.0%}** of the variance of the $p = 4$ weights, and the "
    f"last second of the flights holds {last_share:.2%} of the total weight. With a discounted return and flights "
    f"cut at 8 s, the return ahead falls with the time left far more than it differs between flights: here $p = 4$ "
    f"mostly down-weights the late, hovering part of every flight, and tilts only a little towards the better "
    f"flights."))
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
rwdtp = RWDTP(p=4.0, **settings, verbose=False).fit(data)
bc = RWDTP(p=0.0, **settings, verbose=False).fit(data)  # p = 0: behaviour cloning
print(f"fit: RWDTP {rwdtp.fit_time_:.1f} s, DTP-BC {bc.fit_time_:.1f} s")
"""),
md(r"""
## Section 5 · Hover at 1.0, 0.8 and 0.6 m without retraining

The same fitted trees fly three targets; only the env's `z_target` changes. Each policy flies the test block
(the same env seeds for every target and policy) and we measure the **final error** $|z - z^\ast|$ averaged
over the last second of each 8-second flight.

**Think first:** the data only ever show a 1 m target. Which target should be hardest?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
targets = (1.0, 0.8, 0.6)
flyers = {"RWDTP (p = 4)": rwdtp, "DTP-BC (p = 0)": bc}


def final_error(z, z_target):
    # mean |z - z_target| over the last second of one flight; z holds the height after every step
    return float(np.abs(z[-CONTROL_HZ:] - z_target).mean())


rows, heights = [], {}
for z_target in targets:
    goal_env = gym.make(HOVER_GOAL_ID, z_target=z_target)
    for label, policy in flyers.items():
        for seed in range(TEST_SEED, TEST_SEED + TEST_FLIGHTS):
            z = np.array([info["z"] for info in record_episode(policy, goal_env, seed=seed)["infos"]])
            heights.setdefault((label, z_target), z)
            rows.append({"z_target": z_target, "policy": label, "final error (cm)": 100 * final_error(z, z_target)})
    goal_env.close()
flights = pd.DataFrame(rows)
errors = flights.groupby(["z_target", "policy"])["final error (cm)"].agg(
    mean="mean", se=lambda e: e.std(ddof=1) / np.sqrt(len(e)), flights="size")
errors.round(2)
"""),
md(r"""
Mean final error in cm, ± one standard error over the test flights (`se`), one fit per policy.
"""),
code(r"""
fig, ax = plt.subplots(figsize=(8, 4))
for z_target, colour in zip(targets, ("tab:blue", "tab:orange", "tab:green")):
    z = heights[("RWDTP (p = 4)", z_target)]
    ax.plot(np.arange(len(z)) / CONTROL_HZ, z, color=colour, label=f"RWDTP, z_target = {z_target} m")
    ax.axhline(z_target, color=colour, linestyle="--", linewidth=1)
ax.set(xlabel="time (s)", ylabel="height z (m)",
       title="One policy trained at z = 1 flies to 1.0, 0.8 and 0.6 m (first test flight; dashed: targets)")
ax.legend(loc="lower right");
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
def cell(z_target, policy):
    row = errors.loc[(z_target, policy)]
    return f"{row['mean']:.1f} ± {row['se']:.1f} cm"

better = [z for z in targets if errors.loc[(z, "RWDTP (p = 4)"), "mean"] + 2 * errors.loc[(z, "RWDTP (p = 4)"), "se"]
          < errors.loc[(z, "DTP-BC (p = 0)"), "mean"] - 2 * errors.loc[(z, "DTP-BC (p = 0)"), "se"]]
worse = [z for z in targets if errors.loc[(z, "RWDTP (p = 4)"), "mean"] - 2 * errors.loc[(z, "RWDTP (p = 4)"), "se"]
         > errors.loc[(z, "DTP-BC (p = 0)"), "mean"] + 2 * errors.loc[(z, "DTP-BC (p = 0)"), "se"]]
rw_errors = {z: errors.loc[(z, "RWDTP (p = 4)"), "mean"] for z in targets}
worst = max(rw_errors, key=rw_errors.get)
worst_ratio = rw_errors[worst] / rw_errors[1.0]
display(Markdown(
    f"Over {TEST_FLIGHTS} test flights per target, RWDTP ends {cell(1.0, 'RWDTP (p = 4)')} from the 1.0 m target "
    f"it was trained at, and {cell(0.8, 'RWDTP (p = 4)')} and {cell(0.6, 'RWDTP (p = 4)')} from the new 0.8 m and "
    f"0.6 m targets, without retraining. DTP-BC misses by {cell(1.0, 'DTP-BC (p = 0)')}, "
    f"{cell(0.8, 'DTP-BC (p = 0)')} and {cell(0.6, 'DTP-BC (p = 0)')}. RWDTP's hardest target is "
    f"**{worst} m** ({cell(worst, 'RWDTP (p = 4)')}, {worst_ratio:.1f} times its error at the trained 1.0 m). "
    f"This RWDTP fit beats this DTP-BC fit by more than two flight standard errors at {len(better)} of the 3 "
    f"targets" + (f" ({', '.join(f'{z} m' for z in better)})" if better else "")
    + (f", and trails it at {', '.join(f'{z} m' for z in worse)}" if worse else "")
    + ". One fit each: the spread between fits is not in the ±."))
"""),
md(r"""
## Takeaways
- HoverAviary is small enough to rebuild: one rigid body, four forces per physics step, the Crazyflie's constants.
- Putting the goal into the observation ($z^\ast - z$) lets one fit fly new targets: the trees learned "how to
  act at this distance from the target". It carries over imperfectly: the table above gives the error at each
  height, the sentence below it the hardest one.
- The reward is flat near the target, and a discounted return ahead falls with the time left in a flight far more
  than it differs between flights (Section 4): return weights here mostly say *when*, a little *how well*. That
  still changes what the trees fit: this RWDTP fit and this DTP-BC fit hover differently (the sentence under the
  table says where RWDTP is ahead beyond the flights' noise); with one fit each, the spread between fits is not
  measured.
- Quick mode flies on 30 flights of data and 2 test flights per target: its numbers check that the code runs;
  read the full-mode ones.

## Exercises

### Exercise 1 · How flat is flat?

Compute the effective sample size $n_\text{eff} = (\sum w)^2 / \sum w^2$ of the RWDTP weights for $p = 16$
(same $\gamma = 0.99$), as a fraction of the number of samples.
"""),
code(r"""
def check_n_eff(fraction):
    assert fraction is not None, "set your_fraction first"
    w = rwdtp_weights(data.rewards, data.episode_starts, gamma=0.99, p=16.0)
    expected = w.sum() ** 2 / (w ** 2).sum() / len(w)
    assert np.isclose(fraction, expected, rtol=1e-6), "(sum w)^2 / sum(w^2), divided by the number of samples"
    print(f"correct: even p = 16 keeps {fraction:.0%} of the samples' worth")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
your_fraction = None  # your code
check_n_eff(your_fraction)
"""),
code(r"""
# Worked solution
w = rwdtp_weights(data.rewards, data.episode_starts, gamma=0.99, p=16.0)
check_n_eff(w.sum() ** 2 / (w ** 2).sum() / len(w))
""", hidden=True),
md(r"""
### Exercise 2 · What if the observation kept the absolute height?

Write `absolute_height_data(dataset)`: the same data, but with the absolute height $z = 1 - $ `observation[2]`
in place of the distance to the target, as an `OfflineDataset` for `dtp/Hover-v0` (`HOVER_ID`). The check tests
the data, then fits RWDTP on it (the settings above, $p = 4$), flies it in `dtp/Hover-v0` asked for
`z_target=0.6` (seed `TEST_SEED`) and prints where it hovers. **Think first:** where will it hover, and why?
"""),
code(r"""
def check_absolute(absolute_height_data):
    assert absolute_height_data is not None, "write absolute_height_data(dataset) first"
    absolute = absolute_height_data(data)
    assert isinstance(absolute, OfflineDataset), "build an OfflineDataset (OfflineDataset.from_arrays)"
    assert absolute.env_id == HOVER_ID, f"the data belong to {HOVER_ID}, whose observation holds the height"
    assert np.allclose(absolute.observations[:, 2], 1.0 - data.observations[:, 2]), "z = 1 - observation[2]"
    others = [j for j in range(data.observations.shape[1]) if j != 2]
    assert np.array_equal(absolute.observations[:, others], data.observations[:, others]), "only entry 2 changes"
    for name in ("actions", "rewards", "episode_starts"):
        assert np.array_equal(getattr(absolute, name), getattr(data, name)), f"the {name} stay as they were"
    policy = RWDTP(p=4.0, **settings, verbose=False).fit(absolute)
    absolute_env = gym.make(HOVER_ID, z_target=0.6)
    z = np.array([info["z"] for info in record_episode(policy, absolute_env, seed=TEST_SEED)["infos"]])
    absolute_env.close()
    final_height = float(z[-CONTROL_HZ:].mean())
    print(f"correct data. Asked for 0.6 m, the absolute-height policy hovers at {final_height:.2f} m (mean over "
          "the last second): " + ("near the 1 m of its data, because its observation cannot hold the new target."
                                   if abs(final_height - 1.0) < 0.15 else "not near the 1 m of its data."))
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
absolute_height_data = None  # your function: replace observation[2] by 1 - observation[2]
check_absolute(absolute_height_data)
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
# Worked solution: OfflineDataset.from_arrays builds a dataset from arrays; the env id says which env it belongs to.
def absolute_height_data(dataset):
    observations = dataset.observations.copy()
    observations[:, 2] = 1.0 - observations[:, 2]
    return OfflineDataset.from_arrays(
        observations, dataset.actions, dataset.rewards, dataset.episode_starts, dataset.action_space,
        env_id=HOVER_ID, dataset_id="dtp/drone/hover-absolute-z", observation_names=list(dataset.observation_names))


check_absolute(absolute_height_data)
""", hidden=True),
md(r"""
## Questions
1. Why does a policy trained only at $z^\ast = 1$ m fly to 0.6 m when the observation holds $z^\ast - z$?
2. Why do the weights here mostly say *when* in a flight a step falls (Section 4), and how can such weights
   still change how well the policy hovers? What would make them say more about *how well*?
3. Why do all policies and targets fly the same env seeds?
4. Near the ground, would the goal-conditioned trick still work? What changes there?

**Next:** [08 · Delayed rewards](08_delayed_rewards.ipynb): what weighting and conditioning need from the rewards.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
print(f"this run took {(time.perf_counter() - lesson_start) / 60:.1f} min")
"""),
]
write(sys.argv[1] if len(sys.argv) > 1 else str(Path(__file__).resolve().parents[2] / "notebooks") + "/" + "07_drone.ipynb", cells)
