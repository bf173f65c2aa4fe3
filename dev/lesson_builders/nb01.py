import sys; from pathlib import Path; sys.path.insert(0, str(Path(__file__).resolve().parent))
from nbbuild import md, code, write

cells = [
md(r"""
# 01 · CartPole and Pendulum: decision tree policies from medium data

**You need:** [00 · Start here](00_start_here.ipynb). **Run time:** under a minute (full and quick mode) on a
2-core CPU; the last cell prints this run's. **Next:** [02 · MuJoCo locomotion](02_mujoco_locomotion.ipynb).
Terms: [glossary](glossary.md). Scores and their ±: [how to read our numbers](reading_our_numbers.md).

**What you will learn**
- how an offline dataset is laid out (flat arrays, episode starts) and what *medium* data look like;
- the return $R_t$ and the RWDTP weights $w_n = \tilde R_n^{\,p}$, by hand and checked against the package;
- that **RWDTP is one weighted XGBoost fit** and **RCDTP is one plain XGBoost fit on $(s, \mathrm{RTG}, t)$**:
  you will rebuild both with bare `xgboost` and check they act identically;
- to choose a setting on *validation* episodes and report on a disjoint *test* block.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
import time

from dtp_course.config import quick_mode

lesson_start = time.perf_counter()
print("mode:", "quick (DTP_QUICK=1: small datasets, short evaluations)" if quick_mode() else "full")
"""),
md(r"""
## Setup
Everything comes from `dtp_course` (datasets, the two policies, evaluation) plus numpy, XGBoost and matplotlib.
"""),
code(r"""
import gymnasium as gym
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import xgboost as xgb
from IPython.display import Markdown, display

from dtp_course import RCDTP, RWDTP, evaluate, load_dataset, plots
from dtp_course.config import pick
from dtp_course.policies import rcdtp_features
from dtp_course.returns import discounted_returns, episode_timesteps, return_weights, returns_to_go

# Two disjoint blocks of evaluation episodes (each episode starts from its own env seed).
VALIDATION = dict(seed=20_000_000, episodes=pick(20, 5))   # for choosing settings
TEST = dict(seed=30_000_000, episodes=pick(50, 10))         # for reporting, looked at once
print("validation:", VALIDATION, "| test:", TEST)
"""),
md(r"""
## Section 1 · The data

`dtp/cartpole/medium-v0` is a real [Minari](https://minari.farama.org) dataset that this course *generates* on
first use (nothing is downloaded). The demonstrator is a linear state-feedback controller that balances the pole
for all 500 steps; it is made *medium* by handing a random fraction $\varepsilon \sim U(0.35, 0.75)$ of its steps
(drawn per episode) to a random push. It plays the part of d3rlpy's classic-control datasets; it is not the same data.

`load_dataset` returns flat arrays: one row per step, the episodes back to back, and a flag at each episode's start.
"""),
code(r"""
cartpole = load_dataset("dtp/cartpole/medium-v0")
print(cartpole)
print("observation names:", cartpole.observation_names)
print("observations", cartpole.observations.shape, "| actions", cartpole.actions.shape, cartpole.actions[:10])
print("episode_starts", cartpole.episode_starts[:3], "... | timesteps", cartpole.timesteps[:3])
"""),
md(r"""
The dataset stores two reference returns, measured when it was made: a uniformly random policy and the
noise-free demonstrator. Scores are normalized as in D4RL,

$$\text{score} = 100 \cdot \frac{R - R_\text{random}}{R_\text{expert} - R_\text{random}} ,$$

so 0 is random and 100 is the demonstrator. For these two classic-control tasks there is only our scale: D4RL has
no CartPole or Pendulum data.

**Think first:** the pushes are random, left as often as right. Will the data's episodes mostly reach 500 steps?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
returns = cartpole.episode_returns()
print(f"{cartpole.n_episodes} episodes: mean return {returns.mean():.1f}, median {np.median(returns):.0f}, "
      f"{(returns >= 500).mean():.0%} reach 500; normalized score of the mean {cartpole.normalized_score(returns.mean()):.1f}")
plots.episode_returns(cartpole);
"""),
code(r"""
# NBVAL_CHECK_OUTPUT
print("expert reference:", cartpole.ref_max_score, "(CartPole-v1 ends episodes at 500 steps)")
"""),
md(r"""
## Section 2 · Returns and weights, in plain numpy

RWDTP weighs every sample by how well the rest of its episode went. With $T$ the episode's last step,

$$R_t = \sum_{k=t}^{T} \gamma^{\,k-t}\, r_k, \qquad
\tilde R_n = \frac{R_n - \min_m R_m}{\max_m R_m - \min_m R_m}, \qquad
w_n = \tilde R_n^{\,p} .$$

$R_t$ restarts at every episode start; the min and max run over the whole dataset. Here is $R_t$ of the first
episode with a plain loop, checked against the package's vectorised function.
"""),
code(r"""
gamma = 0.99
first_episode_length = np.flatnonzero(cartpole.episode_starts)[1]
r = cartpole.rewards[:first_episode_length]

by_hand = np.zeros(first_episode_length)
running = 0.0
for t in reversed(range(first_episode_length)):
    running = r[t] + gamma * running       # R_t = r_t + gamma * R_{t+1}
    by_hand[t] = running

package = discounted_returns(cartpole.rewards, cartpole.episode_starts, gamma)
print("first episode length:", first_episode_length, "| R_0 by hand:", round(by_hand[0], 3))
assert np.allclose(by_hand, package[:first_episode_length])
print("loop and package agree")
"""),
md(r"""
$p = 0$ gives every sample weight 1: plain behaviour cloning (DTP-BC). Larger $p$ puts the weight on the best samples.
The *effective sample size* $n_\text{eff} = (\sum_n w_n)^2 / \sum_n w_n^2$ says how many equally weighted samples
that is worth.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
R = discounted_returns(cartpole.rewards, cartpole.episode_starts, gamma=1.0)
R_tilde = (R - R.min()) / (R.max() - R.min())
fig, ax = plt.subplots(figsize=(6, 3))
for p in (0, 1, 4):
    w = R_tilde ** p
    assert np.allclose(w, return_weights(R, p))  # the same as the package
    n_eff = w.sum() ** 2 / (w ** 2).sum()
    ax.hist(w, bins=40, histtype="step", linewidth=2, label=f"p = {p}: n_eff = {n_eff:,.0f} of {len(w):,}")
ax.set(xlabel=r"sample weight $w = \tilde R^{\,p}$", ylabel="samples (log scale)", yscale="log",
       title="Higher p: most samples count for little")
ax.legend();
"""),
md(r"""
## Section 3 · RWDTP is one XGBoost call

With the weights in hand, the policy is $K$ gradient-boosted trees of depth $D$ fitted to the actions,
minimising the weighted squared error

$$J(\pi) = \sum_n w_n \, \lVert a_n - \pi(s_n) \rVert^2 .$$

CartPole's actions are discrete (push left or right), so here it is a classification with the same weights. The
paper starts from $K = 100$, $D = 11$.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
rwdtp_settings = dict(gamma=1.0, p=1.0, n_estimators=100, max_depth=11, seed=0)
print("RWDTP settings:", rwdtp_settings)

w = return_weights(discounted_returns(cartpole.rewards, cartpole.episode_starts, gamma=1.0), p=1.0)
trees = xgb.XGBClassifier(n_estimators=100, max_depth=11, tree_method="hist", random_state=0)
start = time.perf_counter()
trees.fit(cartpole.observations, cartpole.actions, sample_weight=w)
print(f"plain XGBClassifier: fit {time.perf_counter() - start:.2f} s on {len(cartpole):,} samples")
"""),
md(r"""
`RWDTP` wraps exactly that fit (plus the checks, clipping and saving) behind scikit-learn's `fit` and `predict`.
The two must choose the same action in every state:
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
rwdtp = RWDTP(**rwdtp_settings, verbose=False).fit(cartpole)
same = np.array_equal(rwdtp.predict(cartpole.observations), trees.predict(cartpole.observations))
assert same
print(f"RWDTP fit {rwdtp.fit_time_:.2f} s; the same action as the plain fit in all {len(cartpole):,} states")
"""),
md(r"""
Evaluate on the **test block**: its episodes run side by side, one batched prediction per step.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
rwdtp_cartpole = evaluate(rwdtp, cartpole, progress=False, **TEST)
rwdtp_cartpole
"""),
code(r"""
# NBVAL_CHECK_OUTPUT
print("RWDTP balances at the expert's level (mean >= 475 of 500):", rwdtp_cartpole.mean_return >= 475)
"""),
md(r"""
## Section 4 · RCDTP: condition on the return you want

RCDTP needs no weights. Its inputs are the state, the undiscounted **return-to-go** and the **timestep**, and it is
fitted by plain squared error:

$$\mathrm{RTG}_t = \sum_{k=t}^{T} r_k, \qquad J(\pi) = \sum_n \lVert a_n - \pi(s_n, \mathrm{RTG}_n, t_n) \rVert^2 .$$

At run time you choose a **start target** $g_0$; after each step the target drops by the reward received,
$g_{t+1} = g_t - r_t$, and the policy reads $(s_t, g_t, t)$. The paper starts from $K = 1000$, $D = 6$; on data
this small we use $K = 200$.
"""),
code(r"""
rtg = returns_to_go(cartpole.rewards, cartpole.episode_starts)
t = episode_timesteps(cartpole.episode_starts)
features = np.column_stack([cartpole.observations, rtg, t])
print("features per sample:", features.shape[1], "=", cartpole.observation_names + ("return-to-go", "timestep"))
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
rcdtp_settings = dict(n_estimators=200, max_depth=6, seed=0)
print("RCDTP settings:", rcdtp_settings)
rcdtp = RCDTP(**rcdtp_settings, verbose=False).fit(cartpole)
print(f"RCDTP fit {rcdtp.fit_time_:.2f} s")
"""),
md(r"""
`reset`, `act` and `observe` carry the target along. Here is one episode by hand, asking for 500:
"""),
code(r"""
env = gym.make("CartPole-v1")
observation, _ = env.reset(seed=123)
rcdtp.reset(target_return=500.0)
episode_return, done = 0.0, False
while not done:
    action = rcdtp.act(observation)               # reads (s_t, g_t, t)
    observation, reward, terminated, truncated, _ = env.step(action)
    rcdtp.observe(reward)                         # g_{t+1} = g_t - r_t; t += 1
    episode_return += reward
    done = terminated or truncated
env.close()
print("return:", episode_return, "| target left:", rcdtp.target_return[0], "| steps:", rcdtp.timestep[0])
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
rcdtp_cartpole = evaluate(rcdtp, cartpole, target_return=500.0, progress=False, **TEST)
rcdtp_cartpole
"""),
code(r"""
# NBVAL_CHECK_OUTPUT
print("RCDTP balances at the expert's level (mean >= 475 of 500):", rcdtp_cartpole.mean_return >= 475)
"""),
md(r"""
## Section 5 · Pendulum: continuous torque

`dtp/pendulum/medium-v0`: an energy-pumping swing-up with a PD balancer, whose torque gets Gaussian noise with a
standard deviation drawn per episode from $U(0.5, 4)$ N·m. The actions are continuous, so the trees are
regressors and their output is clipped to ±2 N·m.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
pendulum = load_dataset("dtp/pendulum/medium-v0")
pendulum_returns = pendulum.episode_returns()
print(pendulum, f"\nmean return {pendulum_returns.mean():.0f} (random {pendulum.ref_min_score:.0f}, "
      f"expert {pendulum.ref_max_score:.0f})")
plots.episode_returns(pendulum);
"""),
md(r"""
A Pendulum episode's return depends on where it starts: an upright start costs almost nothing, a hanging one
costs even the expert a long swing-up. A discount $\gamma = 0.99$ makes $R_t$ about the next ~100 steps rather than the whole episode, and
$p = 4$ leans on the calmest demonstrations. These two are fixed for this lesson, not chosen here; Exercise 1
compares $p = 0$ and $p = 4$ on validation episodes.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
pendulum_rwdtp_settings = dict(gamma=0.99, p=4.0, n_estimators=100, max_depth=11, seed=0)
print("RWDTP settings:", pendulum_rwdtp_settings)
rwdtp_pendulum_policy = RWDTP(**pendulum_rwdtp_settings, verbose=False).fit(pendulum)
rwdtp_pendulum = evaluate(rwdtp_pendulum_policy, pendulum, progress=False, **TEST)
print(f"fit {rwdtp_pendulum_policy.fit_time_:.2f} s")
rwdtp_pendulum
"""),
md(r"""
### RCDTP, rebuilt with one plain `XGBRegressor`

The features are $(s, \mathrm{RTG}, t)$ as float32; the targets are the torques; the output is clipped to the
action space. Pendulum's policy gets 300 trees of depth 10 (printed below; fixed for this lesson, not chosen
here): a torque law over a swing-up needs finer cuts than CartPole's push left or right. That is all RCDTP is, and the check below proves it on every state of the data.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
pendulum_rcdtp_settings = dict(n_estimators=300, max_depth=10, seed=0)
print("RCDTP settings:", pendulum_rcdtp_settings)
rcdtp_pendulum_policy = RCDTP(**pendulum_rcdtp_settings, verbose=False).fit(pendulum)

rtg = returns_to_go(pendulum.rewards, pendulum.episode_starts)
t = episode_timesteps(pendulum.episode_starts)
X = np.column_stack([pendulum.observations, rtg, t]).astype(np.float32)
plain = xgb.XGBRegressor(n_estimators=300, max_depth=10, tree_method="hist", random_state=0).fit(X, pendulum.actions)
low, high = pendulum.action_space.low, pendulum.action_space.high
plain_actions = np.clip(plain.predict(X).reshape(-1, 1), low, high)
package_actions = rcdtp_pendulum_policy.predict(pendulum.observations, rtg, t)
assert np.array_equal(rcdtp_features(pendulum.observations, rtg, t), X)
assert np.allclose(plain_actions, package_actions, atol=1e-6)
print(f"RCDTP fit {rcdtp_pendulum_policy.fit_time_:.2f} s; the same torque as the plain XGBRegressor "
      f"in all {len(pendulum):,} states (largest difference {np.abs(plain_actions - package_actions).max():.1e} N·m)")
"""),
md(r"""
### Choosing the start target, on validation episodes

Which $g_0$ should RCDTP ask for? The learner of an offline problem knows only the data, so the candidates come
from the data: quantiles of its episode returns. We try each on the **validation** block, keep the best, and only
then run the **test** block once. (Choosing and reporting on the same episodes would flatter the chosen target.)

**Think first:** will the policy achieve a return close to what it is asked for, even when asked for more than
most episodes got?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
quantiles = (0.5, 0.75, 0.9, 0.99, 1.0)
candidates = np.quantile(pendulum_returns, quantiles)
achieved = [evaluate(rcdtp_pendulum_policy, pendulum, target_return=g, progress=False, **VALIDATION)
            for g in candidates]
fig, ax = plt.subplots(figsize=(4.5, 4))
ax.errorbar(candidates, [a.mean_return for a in achieved], yerr=[a.return_sem for a in achieved],
            fmt="o-", capsize=3, label=f"RCDTP, mean ± s.e. over {VALIDATION['episodes']} validation episodes")
ax.plot(candidates, candidates, "--", color="gray", label="achieved = target")
ax.axhline(pendulum.ref_max_score, color="tab:green", linestyle=":", label="expert")
short_of = [q for q, g, a in zip(quantiles, candidates, achieved) if a.mean_return < g - 2 * a.return_sem]
ax.set(xlabel="start target $g_0$ (a quantile of the data's returns)", ylabel="achieved return",
       title="RCDTP asked for quantiles of the data's returns\n"
             + (f"(short of the target from the {short_of[0]:.0%} quantile on)" if short_of else "(never short of it)"))
ax.legend(fontsize=8);
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
best = int(np.argmax([a.mean_return for a in achieved]))
chosen_target = float(candidates[best])
rcdtp_pendulum = evaluate(rcdtp_pendulum_policy, pendulum, target_return=chosen_target, progress=False, **TEST)
print(f"chosen on validation: the {quantiles[best]:.0%} quantile, g_0 = {chosen_target:.0f}, which returned "
      f"{achieved[best].mean_return:.0f} ± {achieved[best].return_sem:.0f} there (± s.e.)")
rcdtp_pendulum
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
def compare(result, value):
    gap = result.mean_return - value
    return "about level with" if abs(gap) < 2 * max(result.return_sem, 1.0) else ("above" if gap > 0 else "below")

data_mean, expert = pendulum_returns.mean(), pendulum.ref_max_score
rwdtp_validation = evaluate(rwdtp_pendulum_policy, pendulum, progress=False, **VALIDATION)
rwdtp_drops = rwdtp_pendulum.mean_return < rwdtp_validation.mean_return - 2 * np.hypot(
    rwdtp_pendulum.return_sem, rwdtp_validation.return_sem)
display(Markdown(
    f"On the test block ({len(rwdtp_pendulum.returns)} episodes; ± one standard error) RWDTP returns "
    f"**{rwdtp_pendulum.mean_return:.0f} ± {rwdtp_pendulum.return_sem:.0f}**, {compare(rwdtp_pendulum, data_mean)} "
    f"the data's mean ({data_mean:.0f}) and {compare(rwdtp_pendulum, expert)} the expert ({expert:.0f}). "
    f"RCDTP returns **{rcdtp_pendulum.mean_return:.0f} ± {rcdtp_pendulum.return_sem:.0f}**, "
    f"{compare(rcdtp_pendulum, data_mean)} the data's mean; the same target gave "
    f"{achieved[best].mean_return:.0f} ± {achieved[best].return_sem:.0f} on the validation block"
    + ((f". RWDTP, which nothing chose, also drops, from {rwdtp_validation.mean_return:.0f} on the validation "
        f"block to {rwdtp_pendulum.mean_return:.0f} on the test block: the two blocks start the pendulum "
        "differently, so part of RCDTP's drop is the blocks, and the rest is picking the best of five targets on "
        f"{VALIDATION['episodes']} episodes. "
        if rwdtp_drops else
        f": a setting picked as the best of five on {VALIDATION['episodes']} episodes looks better there than it is. ")
       if rcdtp_pendulum.mean_return < achieved[best].mean_return
       - 2 * np.hypot(rcdtp_pendulum.return_sem, achieved[best].return_sem) else ". ")
    + "One start target also serves every episode, though what an episode can earn depends on its start (a hanging "
    f"start needs a swing-up; the data's episode returns range from {pendulum_returns.min():.0f} to "
    f"{pendulum_returns.max():.0f}): a target right for one start asks the wrong thing of another. RWDTP has no "
    "start target to get wrong."))
"""),
md(r"""
## Section 6 · What do the trees look at?

XGBoost's *gain* importance: the share of the loss reduction that each feature's splits bought.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
fig, axes = plt.subplots(2, 2, figsize=(11, 6))
plots.feature_importance(rwdtp, ax=axes[0, 0])
plots.feature_importance(rcdtp, ax=axes[0, 1])
plots.feature_importance(rwdtp_pendulum_policy, ax=axes[1, 0])
plots.feature_importance(rcdtp_pendulum_policy, ax=axes[1, 1])
fig.tight_layout()
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
top = lambda policy: policy.feature_names_[int(np.argmax(policy.feature_importances_))]
display(Markdown(f"The CartPole trees split most on **{top(rwdtp)}** (RWDTP) and **{top(rcdtp)}** (RCDTP); "
                 f"the Pendulum trees on **{top(rwdtp_pendulum_policy)}** and **{top(rcdtp_pendulum_policy)}**. "
                 "Lesson 11 reads the trees in detail."))
"""),
md(r"""
## Results
One row per policy, all on the test block: mean return, its standard error over the test episodes, the normalized
score (our scale) and the fit time. There is one fit per row: XGBoost grows the same trees from the same data,
so the ± is evaluation noise only (see [how to read our numbers](reading_our_numbers.md)).
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
rows = [("CartPole", "RWDTP", rwdtp, rwdtp_cartpole, returns), ("CartPole", "RCDTP", rcdtp, rcdtp_cartpole, returns),
        ("Pendulum", "RWDTP", rwdtp_pendulum_policy, rwdtp_pendulum, pendulum_returns),
        ("Pendulum", "RCDTP", rcdtp_pendulum_policy, rcdtp_pendulum, pendulum_returns)]
summary = pd.DataFrame([{"env": env_name, "policy": name, "fit (s)": policy.fit_time_,
                         "data mean return": data_returns.mean(), "test return": result.mean_return,
                         "± s.e.": result.return_sem, "score (ours)": result.mean_score,
                         "test episodes": len(result.returns)}
                        for env_name, name, policy, result, data_returns in rows])
summary.round(2)
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
longest = summary["fit (s)"].max()
display(Markdown(
    "**Takeaways**\n"
    "- A decision tree policy is XGBoost with either **sample weights** (RWDTP, $w = \\tilde R^{\\,p}$) or **two "
    "extra features** (RCDTP, return-to-go and timestep). No critic, no TD (bootstrapped) value targets, no GPU: "
    f"the slowest fit here took {longest:.1f} s.\n"
    f"- From data averaging {returns.mean():.0f} of 500 steps, both policies balance for "
    f"{rwdtp_cartpole.mean_return:.0f} and {rcdtp_cartpole.mean_return:.0f} steps on the test block: the random "
    "pushes average out, and the trees keep the controller.\n"
    "- RCDTP turns *how well should I play?* into an input: "
    + (f"on Pendulum the achieved return fell short of the target from the {short_of[0]:.0%} quantile of the data's "
       "returns on (Section 5's plot). " if short_of else "on Pendulum it reached every quantile it was asked for. ")
    + "Its start target is a setting like any other: choose it on validation episodes, from the data alone.\n"
    "- Report on episodes you did not look at while choosing."))
"""),
md(r"""
## Exercises

Each exercise has a stub to fill in and a check that runs your answer. A worked solution follows in a folded
cell (click the three dots to open it); try first.

### Exercise 1 · What does $p$ buy on Pendulum?

Write `return_vs_p(dataset, powers)`: for each $p$, fit `RWDTP(gamma=0.99, p=p, n_estimators=100, max_depth=11,
seed=0)` and return its mean return on the **validation** block (`**VALIDATION`). The check compares your values
for $p = 0$ and $p = 4$ with fits it makes itself.
"""),
code(r"""
def check_return_vs_p(fn):
    powers = [0, 4]
    means = fn(pendulum, powers)
    assert len(means) == len(powers), "one mean return per p"
    for mean, p in zip(means, powers):
        reference = RWDTP(**(pendulum_rwdtp_settings | {"p": p}), verbose=False).fit(pendulum)
        expected = evaluate(reference, pendulum, progress=False, **VALIDATION).mean_return
        assert np.isclose(mean, expected), f"p = {p} should give {expected:.1f} on the validation block (got {mean:.1f})"
    print("correct:", {p: round(float(m), 1) for p, m in zip(powers, means)})
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
def return_vs_p(dataset, powers):
    # your code: one RWDTP fit and one validation evaluation per p
    raise NotImplementedError("Exercise 1: fill in return_vs_p")

check_return_vs_p(return_vs_p)
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
# Worked solution
def return_vs_p(dataset, powers):
    means = []
    for p in powers:
        policy = RWDTP(gamma=0.99, p=p, n_estimators=100, max_depth=11, seed=0, verbose=False).fit(dataset)
        means.append(evaluate(policy, dataset, progress=False, **VALIDATION).mean_return)
    return means

check_return_vs_p(return_vs_p)
powers = [0, 1, 4, 8]
means = return_vs_p(pendulum, powers)
fig, ax = plt.subplots(figsize=(5, 3))
ax.plot(powers, means, "o-", label=f"RWDTP, mean of {VALIDATION['episodes']} validation episodes")
ax.axhline(pendulum.ref_max_score, color="tab:green", linestyle="--", label="expert")
ax.axhline(pendulum_returns.mean(), color="tab:blue", linestyle=":", label="data average")
ax.set(xlabel="p (0 = behaviour cloning)", ylabel="mean return", title="Pendulum: return against p")
ax.legend(fontsize=8);
""", hidden=True),
md(r"""
### Exercise 2 · The standard error by hand

`rwdtp_pendulum.returns` holds the test block's episode returns. Compute the standard error of their mean (sample
standard deviation with `ddof=1`, divided by $\sqrt{n}$) without `return_sem`.
"""),
code(r"""
def check_sem(value):
    assert value is not None, "set your_sem first"
    assert np.isclose(value, rwdtp_pendulum.return_sem), "sample std (ddof=1) / sqrt(number of episodes)"
    print(f"correct: {value:.2f}; twice that is the smallest difference worth talking about")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
your_sem = None  # your code
check_sem(your_sem)
"""),
code(r"""
# Worked solution
episode_returns = rwdtp_pendulum.returns
check_sem(episode_returns.std(ddof=1) / np.sqrt(len(episode_returns)))
""", hidden=True),
md(r"""
### Exercise 3 · RCDTP's features by hand

Build the RCDTP features of the **first Pendulum episode** with a plain loop: for each step, the observation,
then the sum of the rewards from that step to the episode's end, then the step's index. The first row's
return-to-go is the episode's return.
"""),
code(r"""
def check_features(rows):
    assert rows is not None, "set your_rows first"
    n = np.flatnonzero(pendulum.episode_starts)[1]
    expected = rcdtp_features(pendulum.observations[:n], returns_to_go(pendulum.rewards, pendulum.episode_starts)[:n],
                              episode_timesteps(pendulum.episode_starts)[:n])
    rows = np.asarray(rows, dtype=np.float32)
    assert rows.shape == expected.shape, f"expected shape {expected.shape}, got {rows.shape}"
    assert np.allclose(rows, expected, rtol=1e-5, atol=1e-3), "state, then return-to-go, then timestep"
    print("correct: first row's return-to-go", rows[0, -2], "= the episode's return")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
your_rows = None  # your code: a list of rows [*observation, return_to_go, t]
check_features(your_rows)
"""),
code(r"""
# Worked solution
n = np.flatnonzero(pendulum.episode_starts)[1]
your_rows = []
for t in range(n):
    rtg_t = pendulum.rewards[t:n].sum()
    your_rows.append([*pendulum.observations[t], rtg_t, t])
check_features(your_rows)
""", hidden=True),
md(r"""
## Questions
1. Which $p$ makes RWDTP plain behaviour cloning, and what is the effective sample size then?
2. Why does the RCDTP target drop by $r_t$ after each step, rather than stay fixed?
3. Why are CartPole's trees a *classifier* and Pendulum's a *regressor*, with the same weights and features?
4. The start target was chosen on validation episodes. What would go wrong if we chose it on the test block?
5. Why does "five seeds" of one XGBoost fit not tell you how much the result depends on the data?

**Further reading:** Koirala & Fleming, *Solving Offline Reinforcement Learning with Decision Tree Regression*
(CoRL 2024, [arXiv:2401.11630](https://arxiv.org/abs/2401.11630)), section 3.
**Next:** [02 · MuJoCo locomotion](02_mujoco_locomotion.ipynb): the same two fits on D4RL-style robot data.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
print(f"this run took {(time.perf_counter() - lesson_start) / 60:.1f} min")
"""),
]
write(sys.argv[1] if len(sys.argv) > 1 else str(Path(__file__).resolve().parents[2] / "notebooks") + "/" + "01_cartpole_pendulum.ipynb", cells)
