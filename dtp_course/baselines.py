"""Neural offline-RL baselines from d3rlpy, on any :class:`~dtp_course.dataset.OfflineDataset`.

    policy = train_baseline("iql", dataset, steps=20_000, seconds=300)
    evaluate(policy, dataset)

Every baseline trains under two explicit budgets, gradient ``steps`` and
wall-clock ``seconds``, whichever runs out first; the policy records what it
actually used (``steps_``, ``fit_time_``). d3rlpy is slow on a CPU, so the
budget is part of every result that quotes a baseline. Time the process spent
stopped (``kill -STOP``, a sleeping laptop: a gap of more than
``SUSPENDED_SECONDS`` between two gradient steps) is not training and does not
count against ``seconds`` (``suspended_seconds_`` says how much there was).

The returned policy follows the protocol :func:`dtp_course.evaluation` uses:
``reset(target_return)``, ``act(observation or batch)``, ``observe(reward or
rewards)``. For the Decision Transformer, ``reset`` starts one d3rlpy
stateful wrapper per parallel episode.
"""

import time
from pathlib import Path

import numpy as np

from .errors import InvalidInputError

ALGORITHMS = ("bc", "cql", "iql", "td3+bc", "dt")
# The Decision Transformer's size and optimizer as in its paper (Chen et al., 2021, Gym experiments): embeddings of
# 128 (one linear layer per input), 3 blocks of 1 head, AdamW with weight decay 1e-4 and gradients clipped at norm
# 0.25. d3rlpy's default (two 256-unit layers per embedding) costs 3x as much per gradient step on this CPU
# (1.05 s against 0.34 s, racecar, batch 64) and 2x per action. The paper's 10,000-step learning-rate warm-up is
# left out: our budgets allow a few thousand steps, which would all be spent warming up.
DT_ARCHITECTURE = "embed 128, 3 blocks x 1 head, AdamW wd 1e-4, clip 0.25"
# One gradient step takes well under a second here (DT's, the slowest, about 0.3 s; 1 s with d3rlpy's default
# embeddings). A longer gap between two steps is the process being stopped, not trained: it is left out of the budget.
SUSPENDED_SECONDS = 60.0
_clock = time.perf_counter  # one name for the clock, so a test can stop it


class _OutOfTime(Exception):
    pass


class _Plateau(Exception):
    pass


def _import_d3rlpy():
    """Import d3rlpy without the notice its old ``gym`` dependency prints to stderr (gym is not used)."""
    import contextlib
    import io

    with contextlib.redirect_stderr(io.StringIO()):
        import d3rlpy
    return d3rlpy


def to_mdp_dataset(dataset):
    """The dataset as a d3rlpy ``MDPDataset`` (episodes cut where ours are)."""
    _import_d3rlpy()
    from d3rlpy.constants import ActionSpace
    from d3rlpy.dataset import MDPDataset

    _quiet_d3rlpy()
    ends = np.append(dataset.episode_starts[1:], True)
    terminals = (dataset.terminations & ends).astype(np.float32)
    timeouts = (ends & ~dataset.terminations).astype(np.float32)
    discrete = dataset.is_discrete
    return MDPDataset(
        observations=dataset.observations.astype(np.float32),
        actions=dataset.actions if discrete else dataset.actions.astype(np.float32),
        rewards=dataset.rewards.astype(np.float32),
        terminals=terminals,
        timeouts=timeouts,
        action_space=ActionSpace.DISCRETE if discrete else ActionSpace.CONTINUOUS,
        action_size=int(dataset.action_space.n) if discrete else dataset.actions.shape[1],
    )


def _config(name, discrete, batch_size):
    import d3rlpy.algos as algos
    from d3rlpy.preprocessing import StandardObservationScaler

    scaler = StandardObservationScaler()
    if discrete:
        table = {"bc": algos.DiscreteBCConfig, "cql": algos.DiscreteCQLConfig,
                 "dt": algos.DiscreteDecisionTransformerConfig}
    else:
        table = {"bc": algos.BCConfig, "cql": algos.CQLConfig, "iql": algos.IQLConfig,
                 "td3+bc": algos.TD3PlusBCConfig, "dt": algos.DecisionTransformerConfig}
    if name not in table:
        kind = "discrete" if discrete else "continuous"
        raise InvalidInputError(f"no {name!r} baseline for {kind} actions; choose from {sorted(table)}")
    if name == "dt":  # DT_ARCHITECTURE
        from d3rlpy.models import VectorEncoderFactory
        from d3rlpy.optimizers import AdamWFactory

        return table[name](batch_size=batch_size, observation_scaler=scaler, num_layers=3, num_heads=1,
                           encoder_factory=VectorEncoderFactory([128], exclude_last_activation=True),
                           optim_factory=AdamWFactory(weight_decay=1e-4, clip_grad_norm=0.25))
    return table[name](batch_size=batch_size, observation_scaler=scaler)


def _quiet_d3rlpy():
    """d3rlpy logs every parameter at INFO through structlog; keep warnings only."""
    import logging

    import structlog

    structlog.configure(wrapper_class=structlog.make_filtering_bound_logger(logging.WARNING))


def train_baseline(name, dataset, steps=10_000, seconds=600, seed=0, batch_size=None, progress=True,
                   validate=None, validate_every=1000, patience=None):
    """Train d3rlpy's ``name`` on ``dataset`` within ``steps`` and ``seconds``.

    Parameters
    ----------
    name : {"bc", "cql", "iql", "td3+bc", "dt"}
    dataset : OfflineDataset
    steps : int
        Gradient-step budget.
    seconds : float
        Wall-clock budget; training stops at the first check after it. Validations and suspensions (gaps of
        more than ``SUSPENDED_SECONDS`` between two gradient steps) do not count.
    seed : int
    batch_size : int, optional
        Transitions (DT: context windows) per gradient step. Default 256, and 64
        for the Decision Transformer, as in its paper and d3rlpy (a step on a
        256 x 20-step batch costs ~4x as much CPU).
    validate : callable, optional
        ``validate(policy) -> score``, run every ``validate_every`` gradient steps on the policy as trained so far
        (for example its mean score on a validation block of env seeds). Its time does not count against
        ``seconds``. The run keeps a learning curve (``curve_``) and ends with the best validated parameters.
    validate_every : int
        Gradient steps between validations.
    patience : int, optional
        Stop once this many validations in a row have not beaten the best score (None: train the full budget).

    Returns
    -------
    D3RLPolicy
    """
    d3rlpy = _import_d3rlpy()

    if name not in ALGORITHMS:
        raise InvalidInputError(f"unknown baseline {name!r}; choose from {list(ALGORITHMS)}")
    if steps <= 0 or seconds <= 0:
        raise InvalidInputError("steps and seconds must both be positive budgets")
    _quiet_d3rlpy()
    d3rlpy.seed(seed)
    if batch_size is None:
        batch_size = 64 if name == "dt" else 256
    algo = _config(name, dataset.is_discrete, batch_size).create(device="cpu:0")
    mdp = to_mdp_dataset(dataset)
    done = {"steps": 0, "validation_seconds": 0.0, "suspended_seconds": 0.0, "best": -np.inf, "since_best": 0}
    curve, best_path = [], None
    start, done["last_step"] = _clock(), None  # the first step also builds the networks: never a suspension
    if validate is not None:
        if validate_every <= 0:
            raise InvalidInputError("validate_every must be a positive number of gradient steps")
        if patience is not None and patience <= 0:
            raise InvalidInputError("patience must be a positive number of validations, or None")
        import tempfile

        workdir = tempfile.TemporaryDirectory(prefix="dtp-baseline-")
        best_path = Path(workdir.name) / "best.pt"

    def train_seconds():
        return _clock() - start - done["validation_seconds"] - done["suspended_seconds"]

    def check_budget(algo, epoch, total_step):
        done["steps"] = total_step
        gap = 0.0 if done["last_step"] is None else _clock() - done["last_step"]
        if gap > SUSPENDED_SECONDS:
            done["suspended_seconds"] += gap
        if validate is not None and total_step % validate_every == 0:
            began, trained = _clock(), train_seconds()
            score = float(validate(D3RLPolicy(name, algo, dataset, fit_time=trained, steps=total_step,
                                              budget={"steps": steps, "seconds": seconds})))
            curve.append({"step": total_step, "train_seconds": round(trained, 2), "score": score})
            if score > done["best"]:
                done["best"], done["since_best"] = score, 0
                algo.save_model(str(best_path))
            else:
                done["since_best"] += 1
            done["validation_seconds"] += _clock() - began
            if patience is not None and done["since_best"] >= patience:
                raise _Plateau
        done["last_step"] = _clock()
        if train_seconds() > seconds:
            raise _OutOfTime

    options = dict(n_steps=steps, n_steps_per_epoch=min(steps, 1000), show_progress=progress,
                   save_interval=10**9, experiment_name=f"dtp-{name}", with_timestamp=False,
                   logger_adapter=d3rlpy.logging.NoopAdapterFactory(), callback=check_budget)
    stopped = "steps"
    try:
        algo.fit(mdp, **options)
    except _OutOfTime:
        stopped = "seconds"
    except _Plateau:
        stopped = "plateau"
    fit_time = train_seconds()
    if best_path is not None and best_path.exists():
        algo.load_model(str(best_path))
        workdir.cleanup()
    policy = D3RLPolicy(name, algo, dataset, fit_time=fit_time, steps=done["steps"],
                        budget={"steps": steps, "seconds": seconds})
    policy.curve_, policy.stopped_, policy.suspended_seconds_ = curve, stopped, done["suspended_seconds"]
    policy.best_step_ = max(curve, key=lambda row: row["score"])["step"] if curve else done["steps"]
    return policy


class D3RLPolicy:
    """A trained d3rlpy algorithm behind the evaluate protocol.

    Attributes
    ----------
    name_ : str
    algo_ : d3rlpy algorithm
    fit_time_ : float, seconds of training
    steps_ : int, gradient steps done
    budget_ : dict, the ``steps`` and ``seconds`` allowed
    max_return_ : float, best episode return in the data (default DT target)
    curve_ : list of dict (``step``, ``train_seconds``, ``score``), the validations of the run (empty without)
    stopped_ : "steps", "seconds" or "plateau": which budget ended the run
    best_step_ : int, the gradient step whose parameters the policy holds
    suspended_seconds_ : float, time the run spent stopped (not counted in ``fit_time_``)
    """

    def __init__(self, name, algo, dataset, fit_time, steps, budget):
        self.name_, self.algo_ = name, algo
        self.fit_time_, self.steps_, self.budget_ = fit_time, steps, budget
        self.env_id_, self.dataset_id_ = dataset.env_id, dataset.dataset_id
        self.ref_min_score_, self.ref_max_score_ = dataset.ref_min_score, dataset.ref_max_score
        self.action_space_ = dataset.action_space
        self.max_return_ = float(dataset.episode_returns().max())
        self._wrappers = None
        self.curve_, self.stopped_, self.best_step_, self.suspended_seconds_ = [], None, steps, 0.0

    def __repr__(self):
        return f"D3RLPolicy({self.name_!r}, {self.steps_} steps in {self.fit_time_:.0f} s, {self.dataset_id_!r})"

    def reset(self, target_return=None, n=1):
        """Start episode(s); ``target_return`` float or shape (n_envs,) (DT only; default ``max_return_``)."""
        if self.name_ == "dt":
            target = self.max_return_ if target_return is None else target_return
            targets = np.asarray(target, dtype=float)
            targets = targets if targets.ndim == 1 else np.full(n, float(targets))
            self._wrappers = [self.algo_.as_stateful_wrapper(target_return=float(g)) for g in targets]
            self._rewards = np.zeros(len(targets))
        return self

    def act(self, observation):
        """Action for one observation (obs_dim,) or a batch (n, obs_dim)."""
        batch = np.asarray(observation, dtype=np.float32)
        single = batch.ndim == 1
        batch = batch[None] if single else batch
        if self.name_ == "dt":
            if self._wrappers is None or len(self._wrappers) != len(batch):
                self.reset(n=len(batch))
            actions = np.stack([w.predict(o, float(r)) for w, o, r in zip(self._wrappers, batch, self._rewards)])
        else:
            actions = self.algo_.predict(batch)
        if not self.action_space_.shape == ():
            actions = np.clip(actions, self.action_space_.low, self.action_space_.high)
        return actions[0] if single else actions

    def save(self, path):
        """Write the trained baseline to ``path`` (d3rlpy's ``.d3`` file: config and parameters) and its record
        (budget, steps, seconds, curve, data) to ``path`` + ``.json``, each atomically. Load with
        :func:`load_baseline`."""
        import json

        from .atomic import atomic_target

        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_target(path) as tmp:
            self.algo_.save(str(tmp))
        record = {"name": self.name_, "fit_time": self.fit_time_, "steps": self.steps_, "budget": self.budget_,
                  "curve": self.curve_, "stopped": self.stopped_, "best_step": self.best_step_,
                  "suspended_seconds": self.suspended_seconds_, "env_id": self.env_id_,
                  "dataset_id": self.dataset_id_, "max_return": self.max_return_}
        with atomic_target(path.with_name(path.name + ".json")) as tmp:
            tmp.write_text(json.dumps(record, indent=1) + "\n")
        return path

    def observe(self, reward):
        """Take the rewards of the last step (the Decision Transformer conditions on them)."""
        if self.name_ == "dt":
            self._rewards = np.broadcast_to(np.asarray(reward, dtype=float), (len(self._wrappers),)).copy()


def load_baseline(path, dataset):
    """A baseline written by :meth:`D3RLPolicy.save`, for ``dataset`` (the data it was trained on).

    Raises :class:`~dtp_course.errors.InvalidInputError` when a file is missing or the record names other data.
    """
    import json

    d3rlpy = _import_d3rlpy()
    path = Path(path)
    record_path = path.with_name(path.name + ".json")
    if not path.exists() or not record_path.exists():
        raise InvalidInputError(f"no saved baseline at {path} (it needs {path.name} and {record_path.name})")
    record = json.loads(record_path.read_text())
    if record["dataset_id"] != dataset.dataset_id:
        raise InvalidInputError(f"{path} was trained on {record['dataset_id']!r}, not {dataset.dataset_id!r}")
    _quiet_d3rlpy()
    policy = D3RLPolicy(record["name"], d3rlpy.load_learnable(str(path), device="cpu:0"), dataset,
                        fit_time=record["fit_time"], steps=record["steps"], budget=record["budget"])
    policy.curve_, policy.stopped_, policy.best_step_ = record["curve"], record["stopped"], record["best_step"]
    policy.suspended_seconds_ = record.get("suspended_seconds", 0.0)  # records from before it was kept: none measured
    return policy
