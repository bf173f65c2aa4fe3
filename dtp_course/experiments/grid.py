"""The grid runner: a grid is a list of *cells*; a cell fits one policy, evaluates it and becomes one CSV row.

A cell is a dict: ``dataset_id``, ``algorithm``, ``seed`` and optional
``rewards`` (``"original"`` / ``"delayed"``), ``target`` (RCDTP's start-target
rule), ``track`` (racecar: the track it is driven on), ``episode_steps`` (an
evaluation episode length other than the env's) and policy settings that override the defaults of
:mod:`dtp_course.experiments.settings`. Its row is keyed by the cell and its
full settings, so rows already in the CSV are skipped: a grid that takes hours
can be stopped and resumed. Every row also carries the SHA-256 of the data it
was computed on (``data_sha256``); a grid whose data changed since refuses to
mix old and new rows (``on_stale="recompute"`` moves the old rows to
``<name>_stale.csv`` and computes them again).

**The held-out protocol** (``data/cards`` and the method sheet): a cell with ``block`` is evaluated on a fixed
block of env seeds, ``"validation"`` (choose settings there) or ``"test"`` (report there, at least 50 episodes),
both disjoint from the demonstrators' seeds and from each other; its ``fit`` (0, 1, 2, ...) picks the data it is
fitted on: fit 0 the dataset as stored, fit k > 0 a bootstrap resample of its episodes drawn with seed k, so the
fits of a cell differ by their data and its spread shows training variance as well as evaluation noise. Rows
then carry ``block``, ``fit``, the standard error over the block's episodes (``score_sem``) and the resample's
own ``data_sha256``. Cells without ``block`` keep the older scheme: their ``seed`` picks a block of 10 episodes.

The CSV is rewritten whole, atomically (temporary file, then ``os.replace``)
after every row, so it is never torn. Each new row is added under a lock on the CSV
(:func:`add_row`: lock, read what is there now, add, write), so two grid processes
writing one CSV side by side keep each other's rows.
"""

import contextlib
import csv
import fcntl
import json
import os
import re
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from ..atomic import atomic_target
from ..config import REPO_ROOT, quick_mode
from ..errors import DTPError, InvalidInputError
from . import paper
from . import settings as S

CELL_NAME_KEYS = ("dataset_id", "algorithm", "seed", "rewards", "target", "block", "fit", "track", "episode_steps")
TREE_ALGORITHMS = ("rwdtp", "rcdtp", "dtp-bc")
NEURAL_ALGORITHMS = ("bc", "dt", "iql")


_COMMITTED_ONLY = False   # set by committed_results()


def results_dir():
    """Where grids write and read their CSVs: ``results/``, or ``results/quick/`` in quick mode."""
    return REPO_ROOT / "results" / ("quick" if quick_mode() and not _COMMITTED_ONLY else "")


@contextlib.contextmanager
def committed_results():
    """Within the block, :func:`results_dir` is ``results/`` in quick mode too, so a test grid's cells can be built
    from its committed validation rows (:func:`~dtp_course.experiments.tables.unfinished` reads the committed
    CSVs in either mode). A process-wide switch: build cells inside it, never run a grid (it would write there)."""
    global _COMMITTED_ONLY
    before, _COMMITTED_ONLY = _COMMITTED_ONLY, True
    try:
        yield
    finally:
        _COMMITTED_ONLY = before


@dataclass(frozen=True)
class Algorithm:
    """A cell's ``algorithm`` string, parsed: ``"rwdtp"``, ``"dtp-bc"``, ``"bc"``, ``"rcdtp+iql"``, ...

    Attributes
    ----------
    tree : str or None, ``"rwdtp"``, ``"rcdtp"`` or ``"dtp-bc"``
    neural : str or None, a d3rlpy baseline trained alone (``"bc"``, ``"dt"``, ``"iql"``)
    critic : str or None, the critic that picks among actions around the tree's (``"iql"``)
    """

    tree: Optional[str] = None
    neural: Optional[str] = None
    critic: Optional[str] = None

    @classmethod
    def parse(cls, name):
        parts = name.split("+") if isinstance(name, str) else [None]
        if len(parts) == 1 and parts[0] in TREE_ALGORITHMS:
            return cls(tree=parts[0])
        if len(parts) == 1 and parts[0] in NEURAL_ALGORITHMS:
            return cls(neural=parts[0])
        if len(parts) == 2 and parts[0] in ("rwdtp", "rcdtp") and parts[1] == "iql":
            return cls(tree=parts[0], critic=parts[1])
        raise InvalidInputError(f"unknown algorithm {name!r}: use one of {', '.join(TREE_ALGORITHMS)}, "
                                f"{', '.join(NEURAL_ALGORITHMS)}, rwdtp+iql, rcdtp+iql")


def cell_overrides(cell):
    """The policy settings a cell overrides (everything but what names the cell)."""
    return {k: v for k, v in cell.items() if k not in CELL_NAME_KEYS}


def cell_settings(cell):
    """The full settings a cell's policy is built with: the defaults, then the cell's overrides."""
    algorithm, overrides = Algorithm.parse(cell["algorithm"]), cell_overrides(cell)
    if algorithm.neural in S.NEURAL:
        from ..baselines import DT_ARCHITECTURE

        budget = S.neural_budget(algorithm.neural)
        model = {"architecture": DT_ARCHITECTURE} if algorithm.neural == "dt" else {}  # names the model in the key
        return {"top": budget.top, "steps": budget.steps, "seconds": budget.seconds,
                "validate_every": budget.validate_every, "patience": budget.patience,
                "validate_episodes": budget.validate_episodes, **model, **overrides}
    if algorithm.neural == "iql":
        budget = S.iql_budget()
        return {"steps": budget.steps, "seconds": budget.seconds, **overrides}
    settings = S.LOCOMOTION.tree(algorithm.tree)
    if algorithm.critic:
        budget = S.iql_budget()
        settings.update(steps=budget.steps, seconds=budget.seconds, **S.GUIDED)
    settings = {**settings, **overrides}
    if algorithm.tree == "dtp-bc":
        settings["p"] = 0.0   # whatever the cell carries: DTP-BC is RWDTP with p = 0
    return settings


def _plain(value):
    return value.item() if isinstance(value, np.generic) else value


def row_key(cell):
    """The cell and its full settings as one JSON string; a default ``fit`` (0) or an empty ``block`` or
    ``target`` is left out, so equal cells spelled differently share a key."""
    cell = {k: _plain(v) for k, v in cell.items()
            if not ((k == "fit" and v == 0) or (k in ("block", "target") and v in (None, "")))}
    return json.dumps({**cell, **{k: _plain(v) for k, v in cell_settings(cell).items()}}, sort_keys=True)


_QUANTILE_RULE = re.compile(r"^q(\d+(?:\.\d+)?)(?:\+(\d+(?:\.\d+)?))?$")
_FRACTION_RULE = re.compile(r"^x(\d+(?:\.\d+)?)$")


def start_target(dataset, rule):
    """RCDTP's start target under ``rule``, from the data alone (no reference score) unless the rule says so.

    * None, ``""`` or ``"best"``: the policy's default, the best episode return in the data;
    * ``"qNN"``: the NN % quantile of the data's episode returns (``"q90"``, ``"q100"`` = the best);
    * ``"qNN+MM"``: that quantile plus MM % of the data's return range (``"q100+10"``: above the best);
    * ``"xF"``: F times the best episode return in the data (``"x0.5"``: half of it; a sweep of targets on
      data whose returns are positive: where the best return is negative, F < 1 asks for more than the best);
    * ``"capped"``: the best episode return capped at the dataset's expert reference (uses a reference score).
    """
    if rule in (None, "", "best"):
        return None
    if rule == "capped":
        return capped_target(dataset)
    match = _QUANTILE_RULE.match(str(rule))
    if match and float(match.group(1)) <= 100:
        returns = dataset.episode_returns()
        extra = float(match.group(2) or 0) / 100 * float(returns.max() - returns.min())
        return float(np.quantile(returns, float(match.group(1)) / 100)) + extra
    match = _FRACTION_RULE.match(str(rule))
    if match:
        return float(match.group(1)) * float(dataset.episode_returns().max())
    raise InvalidInputError(f"unknown start-target rule {rule!r}: use 'best', 'capped', 'qNN' (a quantile of the "
                            "data's episode returns, NN <= 100), 'qNN+MM' (plus MM % of their range) or 'xF' "
                            "(F times the best return)")


def capped_target(dataset):
    """min(best episode return in ``dataset``, its expert reference return)."""
    best = float(dataset.episode_returns().max())
    return best if dataset.ref_max_score is None else min(best, float(dataset.ref_max_score))


# First env seed and episodes (full, quick) of each evaluation block; seeds far from every dataset's own.
BLOCKS = {"validation": (20_000_000, (20, 2)), "test": (30_000_000, (50, 2))}


def evaluation_plan(cell):
    """(first env seed, episodes) of a cell's evaluation: its ``block``'s, or the older per-seed block."""
    from ..config import pick

    block = cell.get("block")
    if block is None or block == "":
        episodes = S.evaluation_episodes()
        return evaluation_seed(cell["seed"], episodes), episodes
    if block not in BLOCKS:
        raise InvalidInputError(f"unknown evaluation block {block!r}: use {' or '.join(map(repr, BLOCKS))}")
    first, sizes = BLOCKS[block]
    return first, pick(*sizes)


def bootstrap_episodes(dataset, fit):
    """Fit ``fit``'s data: the dataset itself for 0, else its episodes resampled with replacement (seed ``fit``)."""
    if not (isinstance(fit, (int, np.integer)) and fit >= 0):
        raise InvalidInputError(f"fit must be an integer >= 0 (got {fit!r}); 0 fits the data as stored")
    if fit == 0:
        return dataset
    rng = np.random.default_rng([fit, 0xB007])
    picked = np.sort(rng.integers(0, dataset.n_episodes, dataset.n_episodes))
    return dataset.select_episodes(picked, suffix=f"[bootstrap {fit}]")


def evaluation_seed(seed, episodes):
    """First episode seed of a cell's evaluation: seeds 0, 1, ... get disjoint blocks of ``episodes`` episodes.

    ``evaluate`` resets episode ``i`` with ``seed + i``, so consecutive start seeds would share all but one episode.
    """
    return 10_000 + episodes * seed


class FitMemo:
    """Fitted policies and critics of the dataset a grid is on, reused by its cells (one dataset at a time)."""

    def __init__(self):
        self._dataset_id, self._fits = None, {}

    def get(self, dataset_id, key, make):
        if dataset_id != self._dataset_id:
            self._dataset_id, self._fits = dataset_id, {}
        if key not in self._fits:
            self._fits[key] = make()
        return self._fits[key]


def cell_policy(dataset, cell, memo=None, n_jobs=None):
    """The evaluable policy of a cell and its fit seconds (a guided tree counts its critic too).

    ``n_jobs`` sets XGBoost's threads for a new fit (a Dask worker passes its own); it is not a setting of the
    cell, so it names no fit and no row.
    """
    from ..dataset import content_hash
    from ..fit_cache import fit_or_load, fit_path
    from ..policies import RCDTP, RWDTP

    memo = memo or FitMemo()
    algorithm, settings, seed = Algorithm.parse(cell["algorithm"]), cell_settings(cell), cell["seed"]
    if algorithm.neural in S.NEURAL:
        policy = trained_baseline(dataset, algorithm.neural, settings, seed)
        return policy, policy.fit_time_
    budget = {k: settings.pop(k) for k in ("steps", "seconds") if k in settings}
    critic = None
    if algorithm.neural == "iql" or algorithm.critic:
        # Kept on disk like the other baselines (trained_baseline), so every cell of one data and budget uses the
        # same critic, also after a resume: a wall-clock budget would not give the same steps twice.
        key = ("iql", content_hash(dataset), seed, json.dumps(budget, sort_keys=True))
        critic = memo.get(dataset.dataset_id, key,
                          lambda: trained_baseline(dataset, "iql", {"top": 1.0, **budget}, seed))
        if algorithm.neural == "iql":
            return critic, critic.fit_time_
    guided = {k: settings.pop(k) for k in S.GUIDED if k in settings}
    base = "rcdtp" if algorithm.tree == "rcdtp" else "rwdtp"
    Policy = RCDTP if base == "rcdtp" else RWDTP
    path = fit_path(dataset, base, seed, settings)  # names the data, the settings, and the seed if it matters
    threads = {} if n_jobs is None else {"n_jobs": n_jobs}
    tree = memo.get(dataset.dataset_id, str(path),
                    lambda: fit_or_load(Policy(**settings, **threads, seed=seed, verbose=False), dataset, path))
    if critic is None:
        return tree, tree.fit_time_
    from ..guided import CriticGuided

    return CriticGuided(tree, critic, seed=seed, **guided), tree.fit_time_ + critic.fit_time_


def baseline_path(dataset, name, settings, seed):
    """Where a grid keeps the trained baseline ``name`` with ``settings`` on ``dataset`` (beside the tree fits)."""
    import hashlib

    from ..dataset import content_hash
    from ..fit_cache import models_root

    key = json.dumps({"data": content_hash(dataset), "name": name, "settings": settings, "seed": seed},
                     sort_keys=True)
    digest = hashlib.sha256(key.encode()).hexdigest()[:20]
    return models_root() / f"{dataset.dataset_id.replace('/', '_')}-{name}-{digest}.d3"


def trained_baseline(dataset, name, settings, seed):
    """The d3rlpy baseline of a cell: read back if a grid trained it before, else trained and kept.

    With ``validate_every`` in ``settings`` it is scored every that many gradient steps on the first
    ``validate_episodes`` episodes of the validation block (never the test block), stops once ``patience``
    scores in a row bring no gain or its ``seconds`` run out, and keeps the best validated parameters.
    """
    from ..baselines import load_baseline, train_baseline
    from ..dataset import top_episodes
    from ..evaluation import evaluate

    path = baseline_path(dataset, name, settings, seed)
    data = top_episodes(dataset, settings["top"])
    if path.exists():
        return load_baseline(path, data)
    validate = None
    if settings.get("validate_every"):
        first = BLOCKS["validation"][0]
        episodes = int(settings.get("validate_episodes") or 1)
        validate = lambda policy: evaluate(policy, dataset, episodes=episodes, seed=first,  # noqa: E731
                                           progress=False).mean_score
    policy = train_baseline(name, data, steps=settings["steps"],
                            seconds=settings["seconds"], seed=seed, progress=False, validate=validate,
                            validate_every=settings.get("validate_every") or 1000, patience=settings.get("patience"))
    policy.save(path)
    return policy


def cell_dataset(cell, datasets=None):
    """The data a cell is fitted on: the stored dataset, with delayed rewards if the cell says so."""
    from ..returns import delay_rewards
    from ..store import load_dataset

    datasets = {} if datasets is None else datasets
    if cell["dataset_id"] not in datasets:
        datasets.clear()  # one dataset in memory at a time
        datasets[cell["dataset_id"]] = load_dataset(cell["dataset_id"], progress=False)
    dataset = datasets[cell["dataset_id"]]
    rewards = cell.get("rewards", "original") or "original"
    if rewards == "delayed":
        dataset = dataset.with_rewards(delay_rewards(dataset.rewards, dataset.episode_starts))
    elif rewards != "original":
        raise InvalidInputError(f"unknown rewards {rewards!r}: use 'original' or 'delayed'")
    return bootstrap_episodes(dataset, cell.get("fit", 0) or 0)


def run_cell(cell, datasets=None, memo=None, n_jobs=None):
    """Fit and evaluate one cell: its CSV row (dict)."""
    from ..dataset import content_hash
    from ..evaluation import evaluate
    from ..speed import machine

    dataset = cell_dataset(cell, datasets)
    policy, fit_seconds = cell_policy(dataset, cell, memo, n_jobs=n_jobs)
    first_seed, episodes = evaluation_plan(cell)
    env = evaluation_env(dataset, cell)
    target = start_target(dataset, cell.get("target"))
    result = evaluate(policy, env, episodes=episodes, seed=first_seed, target_return=target, progress=False)
    time_limit = cell.get("episode_steps") or gym_time_limit(dataset.env_id)
    protocol = {}
    if cell.get("block"):
        protocol = {"block": cell["block"], "fit": cell.get("fit", 0), "first_env_seed": first_seed,
                    "score_sem": round(result.score_sem, 2)
                    if episodes > 1 else ""}
    return {"key": row_key(cell), **{k: cell.get(k, "") for k in ("dataset_id", "algorithm", "seed", "rewards")},
            **protocol, **({"track": cell["track"]} if cell.get("track") else {}),
            **({"episode_steps": cell["episode_steps"]} if cell.get("episode_steps") else {}),
            **({"target": cell["target"], "start_target": round(target, 3)} if target is not None else {}),
            "settings": json.dumps(cell_settings(cell), sort_keys=True),
            "fit_seconds": round(fit_seconds, 2), "return_mean": round(result.mean_return, 3),
            "return_std": round(float(np.std(result.returns)), 3), "score": round(result.mean_score, 2),
            "score_d4rl": round(float(paper.d4rl_score(cell["dataset_id"], result.returns).mean()), 2),
            "episodes": episodes,
            **({"early_end_rate": round(float(np.mean(result.lengths < time_limit)), 3)} if time_limit else {}),
            **_training_record(policy),
            "data_sha256": content_hash(dataset), "quick_mode": quick_mode(),
            "machine": machine(), "threads": os.environ.get("OMP_NUM_THREADS", os.cpu_count()),
            "date": time.strftime("%Y-%m-%d")}


def evaluation_env(dataset, cell):
    """Where a cell is evaluated: its dataset's env, on another track (``track``) or cut to another episode
    length (``episode_steps``, e.g. D4RL's 280 kitchen steps).

    The scores keep the dataset's references (random policy and demonstrator on the data's own track), so a
    score on another track says how much of the training-track demonstrator's return the policy keeps there.
    """
    track, steps = cell.get("track"), cell.get("episode_steps")
    if not track and steps is None:
        return dataset
    from functools import partial

    import gymnasium as gym

    from ..envs.tracks import make_track

    if track:
        make_track(track)  # refuses an unknown track in one line
    if steps is not None and (isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 1):
        raise InvalidInputError(f"episode_steps must be a positive whole number of steps (got {steps!r})")
    return partial(gym.make, dataset.env_id, **({"track": track} if track else {}),
                   **({"max_episode_steps": int(steps)} if steps is not None else {}))


def gym_time_limit(env_id):
    """The registered episode length of ``env_id`` (None if it has none): an episode shorter than it ended early
    (a fall, a crash)."""
    import gymnasium as gym

    try:
        return gym.spec(env_id).max_episode_steps
    except gym.error.Error:  # an env id gymnasium does not know: no early-end column
        return None


def _training_record(policy):
    """A neural baseline's gradient steps, why it stopped, its best step and its validation curve (JSON)."""
    if not hasattr(policy, "curve_"):
        return {}
    return {"gradient_steps": policy.steps_, "stopped": policy.stopped_ or "", "best_step": policy.best_step_,
            "curve": json.dumps(policy.curve_)}


# ----------------------------------------------------------------------------- the CSV

def read_rows(path):
    path = Path(path)
    if not path.exists():
        return []
    with path.open(newline="") as handle:
        return list(csv.DictReader(handle))


def write_rows(path, rows):
    """Write ``rows`` (dicts) as a CSV, atomically; the columns are the union of the rows' keys, in order."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    columns = list(dict.fromkeys(key for row in rows for key in row))
    with atomic_target(path) as tmp, tmp.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=columns, restval="")
        writer.writeheader()
        writer.writerows(rows)
        handle.flush()
        os.fsync(handle.fileno())


@contextlib.contextmanager
def _csv_lock(path):
    """An exclusive lock on the CSV ``path`` (a ``.<name>.lock`` file beside it), held for one read-add-write."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path.with_name(f".{path.name}.lock"), "w") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def add_row(path, row):
    """Add ``row`` to the CSV ``path`` as it is on disk now (another process may have added rows since we read
    it); a row already there with the same ``key`` is replaced (a row without a key replaces nothing). Returns
    the rows written."""
    key = row.get("key")
    with _csv_lock(path):
        rows = [r for r in read_rows(path) if key is None or r.get("key") != key] + [row]
        write_rows(path, rows)
    return rows


def stale_rows(cells, rows, datasets=None):
    """Keys of the rows of ``cells`` computed on other data than the data those cells now load."""
    from ..dataset import content_hash

    by_key = {row["key"]: row for row in rows}
    hashes, stale = {}, set()
    for cell in cells:
        row = by_key.get(row_key(cell))
        if row is None:
            continue
        data_id = (cell["dataset_id"], cell.get("rewards", "original") or "original", cell.get("fit", 0) or 0)
        if data_id not in hashes:
            hashes[data_id] = content_hash(cell_dataset(cell, datasets))
        if row.get("data_sha256") != hashes[data_id]:
            stale.add(row["key"])
    return stale


def run_grid(cells, out, progress=True, on_stale="refuse", client=None):
    """Run every cell not yet in ``out`` (CSV) and add its row.

    Parameters
    ----------
    cells : list of dict (see the module docstring)
    out : path of the CSV
    progress : bool, a progress bar of cells done / total
    on_stale : ``"refuse"`` (raise if rows of these cells were computed on other data) or ``"recompute"``
    client : ``distributed.Client`` or None
        With a client, cells run as tasks on its cluster (:mod:`dtp_course.experiments.distributed`);
        rows come back here and only this process writes the CSV.

    Returns
    -------
    pandas.DataFrame of the whole CSV.
    """
    import pandas as pd
    from tqdm.auto import tqdm

    if on_stale not in ("refuse", "recompute"):
        raise InvalidInputError(f"on_stale must be 'refuse' or 'recompute' (got {on_stale!r})")
    out = Path(out)
    rows = read_rows(out)
    datasets = {}
    stale = stale_rows(cells, rows, datasets)
    if stale and on_stale == "refuse":
        raise DTPError(f"{out} holds {len(stale)} rows of this grid computed on other data than the datasets "
                       f"now give (their data_sha256 differs or is missing). Re-run with --recompute-stale "
                       f"(the old rows move to {out.stem}_stale.csv), or write to another --out")
    if stale:
        with _csv_lock(out):
            write_rows(out.with_name(f"{out.stem}_stale.csv"),
                       read_rows(out.with_name(f"{out.stem}_stale.csv")) + [r for r in rows if r["key"] in stale])
            rows = [r for r in read_rows(out) if r["key"] not in stale]
            write_rows(out, rows)
    done = {row["key"] for row in rows}
    todo, seen = [], set()
    for cell in cells:
        key = row_key(cell)
        if key not in done and key not in seen:
            todo.append(cell)
            seen.add(key)
    bar = tqdm(total=len(todo), desc=out.stem, unit="cell", disable=not progress)
    if client is None:
        results = _run_here(todo, datasets)
    else:
        from .distributed import run_on_cluster

        results = run_on_cluster(client, todo)
    for row in results:
        add_row(out, row)
        bar.update(1)
    bar.close()
    return pd.read_csv(out) if out.exists() else pd.DataFrame()


def _run_here(cells, datasets):
    memo = FitMemo()
    for cell in cells:
        yield run_cell(cell, datasets, memo)
