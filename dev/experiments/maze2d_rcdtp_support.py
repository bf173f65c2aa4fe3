"""Does RCDTP fail on umaze because it is asked for returns-to-go the data never hold where it starts? A test.

    OMP_NUM_THREADS=1 python dev/experiments/maze2d_rcdtp_support.py [--kinds stored bootstrap subsample stream]
    OMP_NUM_THREADS=1 python dev/experiments/maze2d_rcdtp_support.py --block test
    OMP_NUM_THREADS=1 python dev/experiments/maze2d_rcdtp_support.py medium --kinds stored bootstrap --resamples 2

The hypothesis (``data/cards/maze2d.md``): on umaze-v2 every step with a return-to-go of 10 or more lies inside
the goal's reward circle, while evaluation starts a median 2.31 m away. RCDTP conditioned on the start target
(q100+400, far above any return in the data) therefore reads (state, return-to-go) pairs no episode holds, its
trees act by extrapolation there, and that extrapolation changes with the draw of the data: twelve draws of the
data scored from 1.6 to 43.3 (``results/maze2d_rcdtp_resamples.csv``).

This changes one thing to test it. Each fit (the same twelve draws, the same RCDTP: K = 1000, D = 6) is played on
the validation block (env seeds 20,000,000 + i, 20 episodes; the test block only with ``--block test``, below)
three times:

* ``as the grid``: the trees read the running target ``g_t`` (start target minus the reward so far);
* ``capped at the data``: the trees read ``min(g_t, c(x_t))``, where ``c(x_t)`` is the highest return-to-go among
  the ``K_NEIGHBOURS`` dataset steps nearest the current position. A rule from the data alone: the policy is
  never asked for more than the data reached from where it is. The running target itself is unchanged;
* ``return and clock capped``: as the last, and the timestep the trees read is ``min(t, tau(x_t))``, the highest
  timestep among the same neighbours. Cut at the planner's arrivals, most episodes are short, so a late step of
  a 300-step evaluation episode is a timestep the data rarely hold at that position: the other feature the trees
  may extrapolate in.

If the hypothesis holds, capping keeps the trees inside their data, so (a) the draws' scores should move closer
together and (b) the fits should agree more on what to do. Part (b) is measured without the env: on 4,000
dataset states the spread (standard deviation across the draws, mean over the two action entries) of the
actions at return-to-go = the start target against the same states at their own return-to-go, by distance from
the goal. Also recorded per play: the shares of steps at which ``g_t`` exceeded ``c(x_t)`` and ``t`` exceeded
``tau(x_t)`` (out of the data's reach).

Fits are kept in the fit cache (``dtp_course.fit_cache``), so a second run only plays. Writes
``results/maze2d_rcdtp_support.csv`` (one row per draw and conditioning) and
``results/maze2d_rcdtp_support_agreement.csv``.

``--block test`` runs once the caps have been looked at on validation only: it plays the test grid's own three fits
(the data as stored, bootstrap resamples 1 and 2) on the test block (env seeds 30,000,000 + i, 50 episodes), under
all three conditionings, and writes ``results/maze2d_rcdtp_support_test.csv`` (no agreement probe), so the
capped policy has a held-out number beside the grid's RCDTP.

``--no-clock`` fits each draw without the timestep (RCDTP's features are then state and return-to-go; the
variants experiment's ``rcdtp, no clock``, there on the fixed-length cut) and plays it as the grid and capped at the
data (``..._noclock.csv``): is dropping the clock as good as capping it?

``--neighbours N`` (default 64) changes how many dataset steps define ``c(x)`` and ``tau(x)``: a check that the
finding does not hang on that number (``..._kN.csv``).

``--quantile Q`` (default 1, the highest) takes the Q-quantile of the neighbours' return-to-go and timestep as
``c(x)`` and ``tau(x)``: a cap below the edge of the data, where few steps shape the trees (files end in ``_qQ``).

``medium`` / ``large`` run the same on that maze (files ``..._medium.csv``, ``..._large.csv``); with ``--kinds stored
bootstrap --resamples 2`` they play only the test grid's three fits, which the fit cache already holds.

A dev experiment (a measurement for the card and lesson 05), not a grid: nothing here chooses a setting of the
test grids.
"""

import argparse
import importlib.util
import time
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.spatial import cKDTree

from dtp_course import RCDTP, evaluate, load_dataset
from dtp_course.demonstrators import maze2d
from dtp_course.experiments import grids, paper, tables
from dtp_course.experiments.grid import BLOCKS, bootstrap_episodes, cell_settings, start_target
from dtp_course.fit_cache import fit_or_load, fit_path
from dtp_course.returns import returns_to_go

K_NEIGHBOURS = 64      # dataset steps that define "what the data reach from here"
REWARD_RADIUS = 0.45   # m: the goal's reward circle (data/cards/maze2d.md)
PROBE_STATES = 4000
CONDITIONINGS = (("as the grid", False, False), ("capped at the data", True, False),
                 ("return and clock capped", True, True))   # (name, cap g_t at c(x_t), cap t at tau(x_t))


def _sibling(name):
    """A module of this folder (dev experiments are scripts, not a package)."""
    spec = importlib.util.spec_from_file_location(name, Path(__file__).with_name(f"{name}.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


resamples = _sibling("maze2d_rcdtp_resamples")   # the same draws as that experiment: subsample_episodes, new_stream


class DataReach:
    """What the data reach near position ``x`` (metres): ``c(x)``, the highest return-to-go, and ``tau(x)``, the
    highest timestep, among the ``k`` nearest dataset steps; with ``quantile`` below 1, that quantile of them."""

    def __init__(self, dataset, k=K_NEIGHBOURS, quantile=1.0):
        self.k, self.quantile = k, quantile
        self.positions = cKDTree(dataset.observations[:, :2])
        self.returns_to_go = returns_to_go(dataset.rewards, dataset.episode_starts)
        self.timesteps = dataset.timesteps

    def __call__(self, observations):
        """``(c, tau)``, each of shape (n,), for observations of shape (n, 4)."""
        _, nearest = self.positions.query(np.asarray(observations)[:, :2], k=self.k)
        if self.quantile == 1.0:
            return self.returns_to_go[nearest].max(axis=1), self.timesteps[nearest].max(axis=1)
        return (np.quantile(self.returns_to_go[nearest], self.quantile, axis=1),
                np.quantile(self.timesteps[nearest], self.quantile, axis=1))


class CappedAtData:
    """A fitted RCDTP whose trees read ``min(g_t, c(x_t))`` instead of ``g_t`` (``cap``) and ``min(t, tau(x_t))``
    instead of ``t`` (``cap_clock``); counts the steps at which ``g_t`` and ``t`` lie beyond the data's reach."""

    def __init__(self, policy, reach, cap=True, cap_clock=False):
        self.policy, self.reach, self.cap, self.cap_clock = policy, reach, cap, cap_clock
        self.steps = self.capped = self.late = 0

    def __getattr__(self, name):   # env and action-space checks read the fitted policy's attributes
        return getattr(self.policy, name)

    def reset(self, target_return=None):
        self.policy.reset(target_return)
        return self

    def act(self, observations):
        reach, latest = self.reach(observations)
        wanted, clock = self.policy.target_return, self.policy.timestep
        self.steps += len(wanted)
        self.capped += int((wanted > reach).sum())
        self.late += int((clock > latest).sum())
        rtg = np.minimum(wanted, reach) if self.cap else wanted
        return self.policy.predict(observations, rtg, np.minimum(clock, latest) if self.cap_clock else clock)

    def observe(self, reward):
        self.policy.observe(reward)
        return self


def draws(dataset, maze, kinds, n):
    """(kind, k, data) for the stored data and ``n`` draws of each other kind, as the resamples experiment."""
    make = {"bootstrap": bootstrap_episodes, "subsample": resamples.subsample_episodes,
            "stream": lambda data, k: resamples.new_stream(data, maze, k)}
    if "stored" in kinds:
        yield "stored", 0, dataset
    for kind in make:
        if kind in kinds:
            for k in range(1, n + 1):
                yield kind, k, make[kind](dataset, k)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("maze", nargs="?", default="umaze", choices=["umaze", "medium", "large"])
    parser.add_argument("--kinds", nargs="+", default=["stored", "bootstrap", "subsample", "stream"],
                        choices=["stored", "bootstrap", "subsample", "stream"])
    parser.add_argument("--resamples", type=int, default=4, help="draws of each kind but the stored one")
    parser.add_argument("--block", choices=["validation", "test"], default="validation",
                        help="test: the test grid's three fits on the test block")
    parser.add_argument("--neighbours", type=int, default=K_NEIGHBOURS,
                        help="dataset steps that define c(x) and tau(x); not the default: files end in _kN")
    parser.add_argument("--quantile", type=float, default=1.0,
                        help="c(x) and tau(x) as this quantile of the neighbours' values (1: the highest); "
                             "not 1: files end in _qQ")
    parser.add_argument("--no-clock", action="store_true",
                        help="fit RCDTP without its timestep (held at 0 in fit and play), as the variants experiment")
    args = parser.parse_args(argv)
    # "no clock": the variants experiment's RCDTP without its timestep, fitted here (the fit cache names RCDTP only)
    Policy = _sibling("maze2d_rcdtp_variants").RCDTPNoClock if args.no_clock else RCDTP
    if args.block == "test":   # the grid's fits 0, 1, 2
        args.kinds, args.resamples = ["stored", "bootstrap"], 2

    dataset = load_dataset(f"dtp/maze2d/{args.maze}-v2", progress=False)
    cell = next(c for c in grids.maze2d_test_cells((0,))
                if c["algorithm"] == "rcdtp" and c["dataset_id"] == dataset.dataset_id)
    settings, rule = cell_settings(cell), cell["target"]
    seed, episodes = BLOCKS[args.block][0], BLOCKS[args.block][1][0]
    goal = np.asarray(maze2d.cell_centre(args.maze, maze2d.GOAL_CELLS[args.maze]))
    probe = np.random.default_rng(0).choice(len(dataset.rewards), PROBE_STATES, replace=False)
    probe_obs, probe_t = dataset.observations[probe], dataset.timesteps[probe]
    probe_distance = np.linalg.norm(probe_obs[:, :2] - goal, axis=1)
    probe_rtg = returns_to_go(dataset.rewards, dataset.episode_starts)[probe]
    # the agreement probe belongs to the default validation run only; the other runs write scores alone
    probes = (args.block == "validation" and not args.no_clock and args.neighbours == K_NEIGHBOURS
              and args.quantile == 1.0)
    print(f"{dataset}; RCDTP {settings}, start target {rule}; {args.block} block: {episodes} episodes from env seed "
          f"{seed}; c(x) the {'highest' if args.quantile == 1 else f'{args.quantile:g}-quantile'} over the "
          f"{args.neighbours} nearest steps of each draw", flush=True)

    rows, probe_actions = [], {"start target": [], "own return-to-go": []}
    for kind, k, data in draws(dataset, args.maze, args.kinds, args.resamples):
        start = time.perf_counter()
        policy = (Policy(**settings, verbose=False).fit(data) if args.no_clock else
                  fit_or_load(Policy(**settings, verbose=False), data, fit_path(data, "rcdtp", 0, settings)))
        fit_seconds = time.perf_counter() - start
        target = start_target(data, rule)
        reach = DataReach(data, k=args.neighbours, quantile=args.quantile)
        for conditioning, cap, cap_clock in CONDITIONINGS[:2] if args.no_clock else CONDITIONINGS:
            player = CappedAtData(policy, reach, cap=cap, cap_clock=cap_clock)
            result = evaluate(player, dataset, episodes=episodes, seed=seed, target_return=target, progress=False)
            rows.append({"data": kind, "k": k, "conditioning": conditioning, "score": round(result.mean_score, 1),
                         "score_sem": round(result.score_sem, 1),
                         "score_d4rl": round(float(paper.d4rl_score(dataset.dataset_id, result.returns).mean()), 1),
                         "steps_beyond_reach": round(player.capped / player.steps, 3),
                         "steps_beyond_clock": round(player.late / player.steps, 3),
                         "start_target": round(target, 1), "fit_or_load_seconds": round(fit_seconds, 1)})
            print(rows[-1], flush=True)
        if probes:
            probe_actions["start target"].append(policy.predict(probe_obs, np.full(PROBE_STATES, target), probe_t))
            probe_actions["own return-to-go"].append(policy.predict(probe_obs, probe_rtg, probe_t))

    table = pd.DataFrame(rows).assign(dataset_id=dataset.dataset_id, target=rule, first_env_seed=seed,
                                      block=args.block, eval_episodes=episodes, neighbours=args.neighbours,
                                      quantile=args.quantile)
    variant = (("_noclock" if args.no_clock else "")
               + ("" if args.neighbours == K_NEIGHBOURS else f"_k{args.neighbours}")
               + ("" if args.quantile == 1.0 else f"_q{args.quantile:g}"))
    path = tables.maze2d_support_path(args.maze, args.block, variant)
    table.to_csv(path, index=False)
    print(table.drop(columns=["dataset_id", "first_env_seed", "block", "eval_episodes", "neighbours", "quantile"])
          .to_string(index=False))
    print(table.groupby("conditioning")["score"].agg(["mean", "std", "min", "max"]).round(1).to_string())
    if not probes:
        return

    bands = pd.cut(probe_distance, [0, REWARD_RADIUS, 1.5, np.inf],
                   labels=[f"< {REWARD_RADIUS} m (in the reward circle)", f"{REWARD_RADIUS}-1.5 m", "> 1.5 m"])
    agreement = []
    for asked, actions in probe_actions.items():
        spread = np.stack(actions).std(axis=0).mean(axis=1)   # (PROBE_STATES,): std across draws, mean over entries
        for band in bands.categories:
            agreement.append({"return_to_go_asked": asked, "distance_to_goal": band, "states": int((bands == band).sum()),
                              "action_spread": round(float(spread[bands == band].mean()), 3)})
    agreement = pd.DataFrame(agreement).assign(draws=len(probe_actions["start target"]), start_target=rule)
    agreement.to_csv(tables.maze2d_support_path(args.maze, args.block, variant, agreement=True), index=False)
    print(agreement.to_string(index=False))


if __name__ == "__main__":
    main()
