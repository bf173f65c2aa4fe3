"""Timing helpers for notebook 10 and ``benchmarks/speed.py``: per-action inference and evaluation overhead.

Every figure is wall-clock time on this machine, measured in this process; report
it with the machine and its load (:func:`machine`), since a second busy process
on a 2-core CPU can double these numbers.
"""

import os
import platform
import time

import gymnasium as gym
import numpy as np

from .evaluation import evaluate


def machine():
    """One line: CPU architecture, cores and the 1-minute load average when measured."""
    return f"{platform.machine()} {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}"


def per_call_seconds(function, repeats=1000, warmup=3):
    """Mean wall-clock seconds of ``function()`` over ``repeats`` calls, after ``warmup`` calls."""
    for _ in range(warmup):
        function()
    start = time.perf_counter()
    for _ in range(repeats):
        function()
    return (time.perf_counter() - start) / repeats


def per_action_seconds(policy, observation, repeats=1000, episode_length=500):
    """Seconds per ``policy.act`` on one observation (shape (obs_dim,)), the control-loop case.

    ``observe(0.0)`` follows every action and ``reset()`` comes every
    ``episode_length`` actions, as in episodes (a Decision Transformer's
    timestep must stay inside the range it was trained on).
    """
    count = [0]

    def step():
        if count[0] % episode_length == 0:
            policy.reset()
        policy.act(observation)
        policy.observe(0.0)
        count[0] += 1

    return per_call_seconds(step, repeats)


class _Recorder:
    """Passes everything to ``policy`` and keeps a copy of each batch of actions."""

    def __init__(self, policy):
        self.policy, self.actions = policy, []

    def act(self, observations):
        actions = self.policy.act(observations)
        self.actions.append(np.array(actions))
        return actions

    def __getattr__(self, name):  # reset, observe, check_env, reference scores, ...
        return getattr(self.policy, name)


def replay_seconds(env_id, actions, seed=0):
    """Seconds the simulator alone needs to replay ``actions`` (a list of batches, one per vector step).

    The vector env is the one ``evaluate`` uses, reset with the same seed, so a
    deterministic simulator retraces the evaluated episodes step for step.
    """
    envs = gym.make_vec(env_id, num_envs=len(actions[0]), vectorization_mode="sync")
    envs.reset(seed=seed)
    start = time.perf_counter()
    for batch in actions:
        envs.step(batch)
    elapsed = time.perf_counter() - start
    envs.close()
    return elapsed


def evaluation_overhead(policy, dataset, episodes=10, seed=0):
    """Time ``evaluate`` against the simulator alone replaying the same actions.

    Returns
    -------
    dict with ``evaluate_seconds``, ``simulator_seconds``, ``ratio`` (evaluate / simulator),
    ``vector_steps`` (steps of the side-by-side envs), ``score`` (mean normalized score, our scale) and
    ``score_d4rl`` (the same episodes on D4RL's scale; NaN where D4RL has no such task).
    """
    from .experiments.paper import d4rl_score

    recorder = _Recorder(policy)
    start = time.perf_counter()
    result = evaluate(recorder, dataset, episodes=episodes, seed=seed, progress=False)
    evaluate_seconds = time.perf_counter() - start
    simulator = replay_seconds(dataset.env_id, recorder.actions, seed)
    return {"evaluate_seconds": evaluate_seconds, "simulator_seconds": simulator,
            "ratio": evaluate_seconds / simulator, "vector_steps": len(recorder.actions),
            "score": result.mean_score, "score_d4rl": float(d4rl_score(dataset.dataset_id, result.returns).mean())}


def one_row(values):
    """The first row of ``values`` as a batch of one, float32 (what ``XGBRegressor.predict`` gets per step)."""
    return np.asarray(values[:1], dtype=np.float32)


METHODS = ("rwdtp", "rcdtp", "bc", "cql", "iql", "dt")   # the order of benchmarks/speed.py's tables


def _stopped_over_fits(stopped):
    """What ended training over a method's fits: ``"plateau"`` when all agree, else ``"plateau (2 of 3 fits),
    seconds (1 of 3 fits)"``."""
    counts = stopped.astype(str).value_counts().sort_index()
    if len(counts) == 1:
        return counts.index[0]
    return ", ".join(f"{name} ({count} of {len(stopped)} fits)" for name, count in counts.items())


def summarize_run(rows, run=None):
    """One run of ``benchmarks/speed.py`` (rows of ``results/speed.csv``), one line per method: means over its fits.

    Parameters
    ----------
    rows : pandas.DataFrame, the CSV's rows (several runs and datasets may be mixed in; one dataset per call)
    run : str or None, the run id (the ``run`` column); None: the latest (ids are start times, YYYYMMDD-HHMMSS)

    Returns
    -------
    (run, table): ``table`` is indexed by method in :data:`METHODS` order, with the means over fits of every
    number column, ``fits``, ``<score> sd over fits`` and ``<score> se`` for ``score`` and ``score_d4rl`` (the
    standard error of the mean: sd over fits / sqrt(fits), or one fit's se over its episodes), ``budget``,
    ``machine`` (at the method's first row), ``stopped`` (what ended training, with counts where the fits differ),
    ``fits out of time`` (how many fits the wall-clock cap stopped) and the ratios
    ``fit / RWDTP`` and ``act / RWDTP`` where RWDTP has rows. Raises ValueError if the run has no rows.
    """
    import pandas as pd

    rows = rows.assign(fit=rows["fit"].fillna(0).astype(int) if "fit" in rows else 0,
                       run=rows["run"].astype(str))
    run = str(run) if run is not None else rows["run"].max()
    part = rows[rows["run"] == run].groupby(["algorithm", "fit"]).tail(1)   # a repeated pair: its last row
    if part.empty:
        raise ValueError(f"run {run} has no rows")
    by = part.groupby("algorithm")
    numbers = [c for c in ("gradient_steps", "fit_seconds", "act_us", "predict_one_row_us", "evaluate_over_simulator",
                           "score", "score_d4rl") if c in part]
    table = by[numbers].mean()
    table["fits"] = by["fit"].nunique()
    for column in ("score", "score_d4rl"):
        table[f"{column} sd over fits"] = by[column].std()
        one_fit = by[f"{column}_sem"].mean() if f"{column}_sem" in part else np.nan
        table[f"{column} se"] = np.where(table["fits"] > 1, table[f"{column} sd over fits"] / np.sqrt(table["fits"]),
                                         one_fit)
    table["budget"], table["machine"] = by["budget"].first(), by["machine"].first()
    table["stopped"] = by["stopped"].agg(_stopped_over_fits)
    table["fits out of time"] = by["stopped"].agg(lambda s: int((s.astype(str) == "seconds").sum()))
    table = table.loc[[m for m in METHODS if m in table.index] + [m for m in table.index if m not in METHODS]]
    if "rwdtp" in table.index:
        table["fit / RWDTP"] = table["fit_seconds"] / table.loc["rwdtp", "fit_seconds"]
        table["act / RWDTP"] = table["act_us"] / table.loc["rwdtp", "act_us"]
    return run, pd.DataFrame(table)
