import sys; from pathlib import Path; sys.path.insert(0, str(Path(__file__).resolve().parent))
from nbbuild import md, code, write

cells = [
md(r"""
# 11 · Explainability: seeing what a tree policy decided

**You need:** [01 · CartPole and Pendulum](01_cartpole_pendulum.ipynb) and the locomotion data of
[02 · MuJoCo locomotion](02_mujoco_locomotion.ipynb). **Run time:** about 5 minutes in full mode on a 2-core
CPU with the datasets on disk (five fits on 1M-step sets; the last cell prints this run's); quick mode about a
minute. **Next:** [12 · Return conditioning](12_return_conditioning.ipynb). Terms: [glossary](glossary.md).
Scores and their ±: [how to read our numbers](reading_our_numbers.md).

**What you will learn**
- how to read one weak policy (a single tree) of a boosted ensemble, and check that the ensemble is the sum of
  its trees;
- what XGBoost's *gain* importance measures (and what it does not), and which observation entries the policies
  split on for CartPole, Pendulum, hopper and walker2d;
- what a policy does over a plane of states: CartPole's push-right boundary and Pendulum's torque surface;
- how far RWDTP's and RCDTP's actions are from each other and from the data.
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

The locomotion sets are the SAC-made `v1` sets of lesson 02 (`data/cards/locomotion.md`): our own demonstrators,
not D4RL's, so the importances below describe *our* hopper and walker2d. The settings are the course's
locomotion defaults, printed here.
"""),
code(r"""
import json

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import xgboost as xgb
from IPython.display import Markdown, display

from dtp_course import RCDTP, RWDTP, evaluate, load_dataset, plots
from dtp_course.config import pick
from dtp_course.demonstrators.classic_control import CARTPOLE_GAINS
from dtp_course.experiments.settings import LOCOMOTION


def make_policy(algorithm, **overrides):
    # RWDTP or RCDTP with the course's locomotion settings, changed by overrides.
    Policy = RCDTP if algorithm == "rcdtp" else RWDTP
    return Policy(**{**LOCOMOTION.tree(algorithm), **overrides}, seed=0, verbose=False)


print("RWDTP:", LOCOMOTION.tree("rwdtp"))
print("RCDTP:", LOCOMOTION.tree("rcdtp"))
cartpole = load_dataset("dtp/cartpole/medium-v0")
pendulum = load_dataset("dtp/pendulum/medium-v0")
cartpole
"""),
md(r"""
## 1 · One tree of the CartPole ensemble

A policy of $K$ trees is hard to read as a whole, but each tree is small. To make the picture readable we fit
RWDTP on CartPole with trees of depth **3** instead of 11: at most eight leaves per tree. CartPole's action is discrete,
so XGBoost fits a binary classifier. Tree $k$ sends a state $s$ to one of its leaves and adds that leaf's value
$f_k(s)$ to the *log-odds of pushing right*:

$$m(s) = b + \sum_{k=1}^{K} f_k(s), \qquad \pi(s) = \begin{cases}\text{right} & m(s) > 0\\ \text{left} & \text{otherwise,}\end{cases}$$

with $b$ a base score.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
shallow = RWDTP(gamma=1.0, p=1.0, n_estimators=100, max_depth=3, seed=0, verbose=False).fit(cartpole)
print(f"fit {shallow.fit_time_:.2f} s;", evaluate(shallow, cartpole, episodes=10, seed=0, progress=False))
"""),
md(r"""
Tree 0, the first weak policy. Move the slider (in a live JupyterLab) to see the others: later trees correct what
the earlier ones got wrong.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
def draw_tree(index):
    plots.tree(shallow, index, title=f"Tree {index} of 100: each leaf adds log-odds of 'push right'")

slider = plots.with_slider(draw_tree, options=range(shallow.n_estimators), value=0, description="tree")
"""),
md(r"""
The ensemble really is the sum of its trees. `pred_leaf=True` tells which leaf each tree sends a state to;
`trees_to_dataframe()` holds every node, and a leaf's value sits in its `Gain` column. Adding the leaf values to
the base score gives the margin $m(s)$ XGBoost itself computes:
"""),
code(r"""
# NBVAL_CHECK_OUTPUT
booster = shallow.model_.get_booster()
states = cartpole.observations[:5]
leaves = booster.predict(xgb.DMatrix(states), pred_leaf=True)          # (5 states, 100 trees): leaf ids
table = booster.trees_to_dataframe().set_index(["Tree", "Node"])["Gain"]  # a leaf's "Gain" is its value
leaf_values = np.array([[table[(tree, leaf)] for tree, leaf in enumerate(row)] for row in leaves])
base = float(booster.predict(xgb.DMatrix(states[:1]), output_margin=True)[0]) - leaf_values[0].sum()
margin_by_hand = base + leaf_values.sum(axis=1)
margin_xgboost = booster.predict(xgb.DMatrix(states), output_margin=True)
print("sum of leaves = XGBoost's margin:", np.allclose(margin_by_hand, margin_xgboost, atol=1e-4))
print("push right exactly when the margin > 0:", np.array_equal(margin_xgboost > 0, shallow.predict(states) == 1))
"""),
md(r"""
## 2 · What the policies split on: gain importance

Each split of a tree reduces the training loss by some amount, its *gain*. XGBoost's `gain` importance, which
`policy.feature_importances_` reports, is the **mean** gain of the splits on each feature, normalised so the
features sum to 1:

$$I_j = \frac{\bar g_j}{\sum_{j'} \bar g_{j'}}, \qquad \bar g_j = \frac{1}{|S_j|}\sum_{\text{splits } n \in S_j} g_n ,$$

where $S_j$ is the set of splits on feature $j$ over all trees. It says which observation entries the policy
*uses*, and how much a typical split on them helps the fit; it does not say which entries cause the policy's
success. A feature split on rarely but well can rank above one split on everywhere; exercise 1 computes the shares
both ways (mean and *total* gain), so you can see how far they move.

**Think first:** hopper's expert hops steadily; its medium policy often falls. Which observation entries would you
expect a policy imitating each to lean on?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
policies = {
    "CartPole medium": RWDTP(gamma=1.0, p=1.0, n_estimators=100, max_depth=11, seed=0, verbose=False).fit(cartpole),
    "Pendulum medium": RWDTP(gamma=0.99, p=4.0, n_estimators=100, max_depth=11, seed=0, verbose=False).fit(pendulum),
}
datasets = {"CartPole medium": cartpole, "Pendulum medium": pendulum}
for robot in ("hopper", "walker2d"):
    for kind in ("expert", "medium"):
        datasets[f"{robot} {kind}"] = load_dataset(f"dtp/{robot}/{kind}-v1")
        policies[f"{robot} {kind}"] = make_policy("rwdtp").fit(datasets[f"{robot} {kind}"])
pd.DataFrame({name: {"steps": len(datasets[name]), "fit seconds": round(p.fit_time_, 1),
                     "features": len(p.feature_names_)} for name, p in policies.items()}).T.astype(
    {"steps": int, "features": int})
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
fig, axes = plt.subplots(2, 3, figsize=(16, 10), gridspec_kw={"height_ratios": [1, 1.7]})
for ax, name in zip(axes.flat, ["CartPole medium", "Pendulum medium", "hopper expert",
                                "hopper medium", "walker2d expert", "walker2d medium"]):
    plots.feature_importance(policies[name], ax=ax, title=f"RWDTP on {name}")
fig.tight_layout()
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
def top_feature(policy):
    return policy.feature_names_[int(np.argmax(policy.feature_importances_))]

top = {name: (top_feature(p), float(np.max(p.feature_importances_))) for name, p in policies.items()}
display(Markdown("Largest gain share of each policy: " + "; ".join(
    f"{name}: **{feature}** ({share:.0%})" for name, (feature, share) in top.items()) + "."))
"""),
md(r"""
### Feature ranking for hopper

The paper ranks hopper's features by importance, on D4RL's hopper data and in a figure whose values this
course does not have, so it cannot set the paper's ranks beside ours: read the pattern here, not a match. Here is
the same kind of table on our hopper data, for RWDTP on expert and medium data and RCDTP on expert data; RCDTP
also sees the return-to-go and the timestep,

$$a = \pi_{\text{RC}}(s_t, \hat R_t, t), \qquad \hat R_t = \sum_{t' \ge t} r_{t'} .$$

Rank 1 is the feature with the largest gain share.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
hopper_expert = datasets["hopper expert"]
rcdtp_hopper = make_policy("rcdtp").fit(hopper_expert)
print(f"RCDTP fit on {len(hopper_expert):,} steps: {rcdtp_hopper.fit_time_:.0f} s")
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
def ranks(policy):
    share = pd.Series(policy.feature_importances_, index=policy.feature_names_)
    return share.rank(ascending=False, method="min").astype("Int64")  # missing where a policy lacks the feature

rank_table = pd.DataFrame({"RWDTP, expert": ranks(policies["hopper expert"]),
                           "RWDTP, medium": ranks(policies["hopper medium"]),
                           "RCDTP, expert": ranks(rcdtp_hopper)})
rank_table.sort_values("RWDTP, expert")
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
conditioning = rank_table.loc[["return-to-go", "timestep"], "RCDTP, expert"]
display(Markdown(
    f"On hopper expert RCDTP ranks the return-to-go **{conditioning['return-to-go']}** and the timestep "
    f"**{conditioning['timestep']}** of {len(rank_table)} features (rank 1: the largest mean gain per split)."))
"""),
md(r"""
## 3 · CartPole: where does the policy push right?

Fix the cart at the centre and at rest, and sweep the pole's two entries: its angle and its angular velocity (the
line after the map says where they rank in CartPole's importance plot). The policy's action over that plane is a
map; the black line is its decision boundary. A sensible balance controller pushes right when the pole falls right (positive angle or angular
velocity).

**Think first:** a linear feedback law $a = \mathbb{1}[k_\theta \theta + k_\omega \dot\theta > 0]$ has a straight
boundary through the origin. Will the trees' boundary be straight?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
cartpole_policy = policies["CartPole medium"]
angles = np.linspace(-0.21, 0.21, 121)            # rad; the episode ends beyond ±0.2095
velocities = np.linspace(-2.0, 2.0, 121)          # rad/s
A, V = np.meshgrid(angles, velocities)
grid = np.column_stack([np.zeros(A.size), np.zeros(A.size), A.ravel(), V.ravel()]).astype(np.float32)
push_right = cartpole_policy.predict(grid).reshape(A.shape)

ax = plots.action_map(angles, velocities, push_right, "pole angle (rad)", "pole angular velocity (rad/s)",
                      "action (0 = push left, 1 = push right)", discrete=True,
                      title="CartPole RWDTP: push right above the black line (cart at rest, centred)")
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
pole_ranks = ranks(cartpole_policy)
shares = pd.Series(cartpole_policy.feature_importances_, index=cartpole_policy.feature_names_)
angle, omega = "pole angle", "pole angular velocity"
display(Markdown(f"In CartPole's importance plot the pole angle ranks **{pole_ranks[angle]}** ({shares[angle]:.0%}) "
                 f"and the angular velocity **{pole_ranks[omega]}** ({shares[omega]:.0%}) of {len(shares)} features."))
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
k_theta, k_omega = CARTPOLE_GAINS[2], CARTPOLE_GAINS[3]
falls_right = (k_theta * A + k_omega * V) > 0      # the demonstrator's law with the cart at rest and centred
agree = float(np.mean(push_right.astype(bool) == falls_right))
display(Markdown(f"The data's controller pushes right when ${k_theta:g}\\,\\theta + {k_omega:g}\\,\\dot\\theta > 0$ "
                 f"here (its law with the cart at rest and centred). The trees push where it does on **{agree:.0%}** "
                 f"of this plane: a staircase that follows its line."))
"""),
md(r"""
## 4 · Pendulum: the torque surface

Pendulum's observation is $(\cos\theta, \sin\theta, \dot\theta)$, so we sweep the angle $\theta$ (0 = upright)
and the angular velocity, and build the observation from them. The torque the trees predict is piecewise constant:
a tree policy is a lookup table over boxes of the state space.
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
pendulum_policy = policies["Pendulum medium"]
thetas = np.linspace(-np.pi, np.pi, 121)          # rad, 0 = upright
omegas = np.linspace(-8.0, 8.0, 121)              # rad/s
T, W = np.meshgrid(thetas, omegas)
pendulum_grid = np.column_stack([np.cos(T.ravel()), np.sin(T.ravel()), W.ravel()]).astype(np.float32)
torque = pendulum_policy.predict(pendulum_grid)[:, 0].reshape(T.shape)

ax = plots.action_map(thetas, omegas, torque, "angle θ (rad, 0 = upright)", "angular velocity θ̇ (rad/s)",
                      "torque (N m)", title="Pendulum RWDTP: swing-up far from upright, balance near θ = 0")
"""),
md(r"""
## 5 · How far apart are the actions? RWDTP, RCDTP and the data on hopper expert

On states of the hopper expert set we compare three actions: RWDTP's, RCDTP's (conditioned on the return-to-go
and timestep the data had at that state) and the dataset's own. The distance is Euclidean in the 3-D action space
(each torque in $[-1, 1]$). The dataset's actions are *samples* of the SAC actor, $\tanh(\mu(s) + \sigma(s)\,\xi)$
with $\xi \sim \mathcal N(0, I)$, so a policy that regresses on them learns their average and cannot, and should
not, match each one.

**Think first:** which pair will be closest?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
from dtp_course.returns import returns_to_go

rng = np.random.default_rng(0)
rows = rng.choice(len(hopper_expert), size=pick(20_000, 2_000), replace=False)
states = hopper_expert.observations[rows]
rtg = returns_to_go(hopper_expert.rewards, hopper_expert.episode_starts)[rows]
rw_actions = policies["hopper expert"].predict(states)
rc_actions = rcdtp_hopper.predict(states, rtg, hopper_expert.timesteps[rows])
data_actions = hopper_expert.actions[rows]

distances = {"RWDTP vs RCDTP": np.linalg.norm(rw_actions - rc_actions, axis=1),
             "RWDTP vs data": np.linalg.norm(rw_actions - data_actions, axis=1),
             "RCDTP vs data": np.linalg.norm(rc_actions - data_actions, axis=1)}
ax = plots.action_distances(distances, title="hopper expert: distance between the actions of each pair, per state")
summary = pd.DataFrame({k: {"median": np.median(v), "90th percentile": np.percentile(v, 90)}
                        for k, v in distances.items()}).round(3)
summary
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
m = summary.loc["median"]
closest = m.idxmin()
why = ("RCDTP also sees the return-to-go and the timestep, which inside one episode nearly name the very sample "
       f"it was fitted on, so its {rcdtp_hopper.n_estimators} trees can follow the sampled actions themselves, "
       "noise included"
       if closest == "RCDTP vs data" else
       "both regress on the sampled actions and land near their average, where the sampling noise cancels")
display(Markdown(
    f"Medians: RWDTP to RCDTP **{m['RWDTP vs RCDTP']:.3f}**, RWDTP to the data **{m['RWDTP vs data']:.3f}**, "
    f"RCDTP to the data **{m['RCDTP vs data']:.3f}**. The closest pair is **{closest}**: {why}."))
"""),
md(r"""
## Takeaways
- A boosted tree policy is a sum of small, readable trees; each leaf adds a fixed amount to the output, and
  `pred_leaf` plus `trees_to_dataframe` trace any action back to the splits that made it.
- `feature_importances_` is the *mean* gain per split, normalised (section 2); it shows which observation entries a
  policy leans on, not why it succeeds. The largest shares are printed under the bar plots.
- Maps over two state variables make the control law visible: CartPole's boundary follows a line through the
  origin in steps; Pendulum's torque surface is a lookup table of boxes.
- Section 5's sentence, rendered from the run, names the closest pair of actions and why: a regression on
  sampled actions lands near their average, unless its inputs let it pick out the samples themselves.

## Exercises

### Exercise 1 · Gain importance by hand

Write `gain_shares(policy, how)`: from `policy.model_.get_booster().trees_to_dataframe()`, each feature's
gain over its splits (rows whose `Feature` is not `"Leaf"`), aggregated by `how` (`"mean"` or `"sum"`),
normalised to sum to 1, as an array in the order of `policy.feature_names_` (XGBoost names the features `f0`,
`f1`, ...). The check compares the mean with `feature_importances_` and the sum with the booster's
`total_gain` scores, on the shallow CartPole policy; then say which feature moves the most between the two.
"""),
code(r"""
def check_gain_shares(gain_shares):
    assert gain_shares is not None, "write gain_shares(policy, how) first"
    total = shallow.model_.get_booster().get_score(importance_type="total_gain")
    total = np.array([total.get(f"f{j}", 0.0) for j in range(len(shallow.feature_names_))])
    for how, expected in (("mean", shallow.feature_importances_), ("sum", total / total.sum())):
        shares = np.asarray(gain_shares(shallow, how), dtype=float)
        assert shares.shape == (len(shallow.feature_names_),), "one share per feature, in feature order"
        assert np.isclose(shares.sum(), 1.0), "the shares sum to 1"
        assert np.allclose(shares, expected, atol=1e-5), \
            f"{how} of the gains of each feature's splits, divided by the sum over features"
    moved = np.abs(gain_shares(shallow, "sum") - gain_shares(shallow, "mean"))
    print(f"correct: the mean equals feature_importances_, the sum the booster's total gain; "
          f"{shallow.feature_names_[int(moved.argmax())]} moves the most ({moved.max():.2f})")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
def gain_shares(policy, how):
    nodes = policy.model_.get_booster().trees_to_dataframe()
    return None  # your code

check_gain_shares(gain_shares)
"""),
code(r"""
# Worked solution
def gain_shares(policy, how):
    nodes = policy.model_.get_booster().trees_to_dataframe()
    splits = nodes[nodes["Feature"] != "Leaf"]
    gain = splits.groupby("Feature")["Gain"].agg(how)
    gain = gain.reindex([f"f{j}" for j in range(len(policy.feature_names_))], fill_value=0.0)
    return (gain / gain.sum()).to_numpy()

check_gain_shares(gain_shares)
compare = pd.DataFrame({"mean gain (XGBoost's)": gain_shares(shallow, "mean"), "total gain": gain_shares(shallow, "sum")},
                       index=shallow.feature_names_).round(3)
compare
""", hidden=True),
md(r"""
### Exercise 2 · One action by hand

A tree ensemble's prediction is the base score $b$ plus the value of the one leaf each tree sends the state to,
$\hat a(s) = b + \sum_k v_k\big(\ell_k(s)\big)$. Write `torque_by_hand(leaf_ids, trees, base_score)` that
computes it from those parts alone: `leaf_ids` holds the leaf node each of the 100 trees reached (from
`booster.predict(dmatrix, pred_leaf=True)`, one row per state), `trees` is the booster's
`trees_to_dataframe()` (a leaf's value is in its `Gain` column), `base_score` is $b$. The function never sees
the state, so `predict` cannot help: the sum must be yours. The check tries it on five Pendulum states of its
own, and then on a table whose leaf values it has changed.

The next cell reads $b$ from the model's saved configuration (`pendulum_base`:
`json.loads(booster.save_config())["learner"]["learner_model_param"]["base_score"]` is a string like
`"[-1.2E-1]"`), not from a state's margin, which would make any leaf sum look right. For a regressor the margin
*is* the prediction. The check ends with your torque at $\theta = 0.3$ rad, $\dot\theta = -1$ rad/s.
"""),
code(r"""
pendulum_state = np.array([[np.cos(0.3), np.sin(0.3), -1.0]], dtype=np.float32)
pendulum_booster = pendulum_policy.model_.get_booster()
pendulum_base = float(json.loads(pendulum_booster.save_config())["learner"]["learner_model_param"]["base_score"]
                      .strip("[]"))


def check_torque_by_hand(torque_by_hand):
    angles = np.random.default_rng(11).uniform(-np.pi, np.pi, 5)
    states = np.column_stack([np.cos(angles), np.sin(angles), np.linspace(-4, 4, 5)]).astype(np.float32)
    leaves = pendulum_booster.predict(xgb.DMatrix(states), pred_leaf=True)
    trees = pendulum_booster.trees_to_dataframe()
    for state, leaf_ids in zip(states, leaves):
        torque = torque_by_hand(leaf_ids, trees, pendulum_base)
        assert torque is not None, "return the torque (one number)"
        expected = float(pendulum_policy.predict(state[None])[0, 0])
        assert np.isclose(float(torque), expected, atol=1e-4), "base score + the sum of the 100 leaf values"
    doubled = trees.assign(Gain=np.where(trees["Feature"] == "Leaf", 2 * trees["Gain"], trees["Gain"]))
    values = doubled.set_index(["Tree", "Node"])["Gain"]
    expected = 1.0 + sum(values[(k, leaf)] for k, leaf in enumerate(leaves[0]))
    assert np.isclose(float(torque_by_hand(leaves[0], doubled, 1.0)), expected, atol=1e-4), \
        "use the table and the base score you are given"
    mine = torque_by_hand(pendulum_booster.predict(xgb.DMatrix(pendulum_state), pred_leaf=True)[0],
                          trees, pendulum_base)
    print(f"correct on 5 states and on a changed table; at theta = 0.3 rad, rate -1 rad/s: {float(mine):.4f} N m")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
def torque_by_hand(leaf_ids, trees, base_score):
    return None  # your code

check_torque_by_hand(torque_by_hand)
"""),
code(r"""
# Worked solution
def torque_by_hand(leaf_ids, trees, base_score):
    values = trees.set_index(["Tree", "Node"])["Gain"]   # a leaf's value sits in its Gain column
    return base_score + sum(values[(tree, leaf)] for tree, leaf in enumerate(leaf_ids))

check_torque_by_hand(torque_by_hand)
""", hidden=True),
md(r"""
### Exercise 3 · The boundary over the cart's own state

Build CartPole's push-right map over **cart position** (-2.4 m to 2.4 m, 121 points) and **cart velocity**
(-2 to 2 m/s, 121 points), with the pole upright and still: an array of shape (121 velocities, 121 positions)
of actions. Does the policy bring the cart back to the centre?
"""),
code(r"""
cart_positions = np.linspace(-2.4, 2.4, 121)       # m
cart_speeds = np.linspace(-2.0, 2.0, 121)          # m/s


def check_cart_map(actions):
    assert actions is not None, "return the (121, 121) array of actions"
    actions = np.asarray(actions)
    assert actions.shape == (121, 121), "rows: cart velocity; columns: cart position"
    X, V = np.meshgrid(cart_positions, cart_speeds)
    states = np.column_stack([X.ravel(), V.ravel(), np.zeros(X.size), np.zeros(X.size)]).astype(np.float32)
    assert np.array_equal(actions, cartpole_policy.predict(states).reshape(X.shape)), \
        "columns 0 and 1 vary, pole angle and angular velocity stay 0"
    print(f"correct: the policy pushes right on {actions.mean():.0%} of this plane")
"""),
code(r"""
# NBVAL_RAISES_EXCEPTION
def cart_map(policy):
    return None  # your code: build the states like section 3, with columns 0 and 1 varying

check_cart_map(cart_map(cartpole_policy))
"""),
code(r"""
# Worked solution
def cart_map(policy):
    X, V = np.meshgrid(cart_positions, cart_speeds)
    states = np.column_stack([X.ravel(), V.ravel(), np.zeros(X.size), np.zeros(X.size)]).astype(np.float32)
    return policy.predict(states).reshape(X.shape)

actions = cart_map(cartpole_policy)
check_cart_map(actions)
ax = plots.action_map(cart_positions, cart_speeds, actions, "cart position (m)", "cart velocity (m/s)",
                      "action (0 = push left, 1 = push right)", discrete=True,
                      title="CartPole RWDTP with the pole upright: where it pushes right")
""", hidden=True),
code(r"""
# NBVAL_IGNORE_OUTPUT
X, V = np.meshgrid(cart_positions, cart_speeds)
law = (CARTPOLE_GAINS[0] * X + CARTPOLE_GAINS[1] * V) > 0     # the demonstrator's law with the pole upright, still
agree = float(np.mean(actions.astype(bool) == law))
display(Markdown(
    f"With the pole upright and still, the cart's own state decides the action. The data's controller "
    f"(${CARTPOLE_GAINS[0]:g}\\,x + {CARTPOLE_GAINS[1]:g}\\,v > 0$) pushes right on {law.mean():.0%} of this plane, "
    f"the trees on **{actions.mean():.0%}**; they agree with it on **{agree:.0%}**. That law pushes the cart further "
    f"the way it is off centre or moving: the pole then tips towards the centre, and the pole's larger terms bring "
    f"the cart back. Compare with the importance bars of section 2."))
"""),
md(r"""
## Questions
1. What does one leaf of a boosted tree contribute to the policy's output, and how is a discrete action read from
   the sum?
2. `feature_importances_` is the mean gain per split. Name a case where a feature ranks high on it but low on the
   total gain.
3. Why does gain importance say which features a policy uses, not which ones cause its success?
4. On states of the data, RCDTP can sit closer to the sampled actions than RWDTP. Why, and does that make it the
   better policy on states the data never visited?
"""),
code(r"""
# NBVAL_IGNORE_OUTPUT
print(f"this run: {(time.perf_counter() - lesson_start) / 60:.1f} minutes")
"""),
md(r"""
**Next:** [12 · Return conditioning](12_return_conditioning.ipynb).
"""),
]
write(sys.argv[1] if len(sys.argv) > 1 else str(Path(__file__).resolve().parents[2] / "notebooks") + "/" + "11_explainability.ipynb", cells)
