"""SAC demonstrators of the three MuJoCo robots: their settings, checkpoint folders and a checked ``train``.

Each robot has one SAC run (:mod:`.sac`) with fixed settings and seed,
checkpointed in ``data/checkpoints/<robot>-sac/`` (not committed). The command
``dtp-course demonstrators train ROBOT [--steps N] [--seed S] [--resume]``
calls :func:`train`, which checks everything before it writes anything:

* ``--steps`` must be a positive integer and ``--seed`` an integer >= 0;
* a new run never replaces a checkpoint: pass ``--resume`` to continue it
  (or delete the folder to start afresh), and ``--resume`` needs one;
* a resumed checkpoint must be readable, of this robot's env, with these
  settings and this seed, and no further than ``--steps``;
* one process trains a folder at a time (a lock file, and a live ``pid`` file
  left by whoever started a run in the background).

A refused call leaves every file as it was. The committed ARS runs
(:mod:`.locomotion`, ``dtp-course demonstrators show ROBOT``) are another thing.
"""

import contextlib
import csv
import json
import os
from dataclasses import asdict, dataclass, replace
from pathlib import Path

from ..config import REPO_ROOT
from ..errors import CorruptFileError, DTPError, InvalidInputError
from .sac import CHECKPOINT_VERSION, SACConfig

__all__ = ["ROBOTS", "SACRobot", "train", "checkpoint_dir", "checkpoint_meta", "status"]

MAX_SEED = 2 ** 31 - 1  # JAX's PRNGKey takes a 32-bit seed


@dataclass(frozen=True)
class SACRobot:
    """One robot's SAC run.

    Attributes
    ----------
    env_id : str, the gymnasium id (actions in [-1, 1])
    target : float, the expert return the run aims for
    config : SACConfig
    seed : int
    """

    env_id: str
    target: float
    config: SACConfig = SACConfig(hidden=256, total_steps=1_000_000)
    seed: int = 0


# Exactly these settings: the runs in data/checkpoints/ were started with them.
ROBOTS = {
    "hopper": SACRobot("Hopper-v5", 3200),
    "halfcheetah": SACRobot("HalfCheetah-v5", 7000),
    "walker2d": SACRobot("Walker2d-v5", 3500),
}

CHECKPOINTS = REPO_ROOT / "data" / "checkpoints"


def checkpoint_dir(robot):
    """``data/checkpoints/<robot>-sac``: the run's checkpoint, curve and actors."""
    return Path(CHECKPOINTS) / f"{robot}-sac"


def _robot(name):
    if name not in ROBOTS:
        raise InvalidInputError(f"unknown robot {name!r}; choose one of {', '.join(sorted(ROBOTS))}")
    return ROBOTS[name]


def _check_int(value, name, low, high=None):
    if isinstance(value, bool) or not isinstance(value, int) or value < low or (high is not None and value > high):
        what = "a positive integer" if low == 1 else f"an integer in [{low}, {high}]"
        raise InvalidInputError(f"{name} must be {what} (got {value!r})")


def checkpoint_meta(path):
    """The settings part of a checkpoint (version, env, config, seed, counters), read without JAX.

    Raises
    ------
    CorruptFileError if the file cannot be read as a checkpoint.
    """
    import numpy as np

    try:
        with np.load(path) as data:
            meta = json.loads(bytes(data["meta"]).decode())
        if not isinstance(meta, dict) or not isinstance(meta.get("counters"), dict) \
                or not isinstance(meta.get("config"), dict):
            raise ValueError("no settings inside")
        int(meta["counters"]["step"])
    except Exception as error:  # zip, pickle or JSON damage all mean the same to the user
        raise CorruptFileError(f"checkpoint {path} is unreadable ({type(error).__name__}: {error}); "
                               f"delete {Path(path).parent} to start the run afresh") from None
    return meta


def _check_resumable(path, robot, config, seed):
    """Refuse (before anything is written) a checkpoint that ``train_sac`` could not continue as asked."""
    meta = checkpoint_meta(path)
    folder = Path(path).parent
    if meta.get("version") != CHECKPOINT_VERSION:
        raise CorruptFileError(f"checkpoint {path} has version {meta.get('version')!r}, this code reads "
                               f"{CHECKPOINT_VERSION}; delete {folder} to start the run afresh")
    if meta.get("env_id") != robot.env_id:
        raise DTPError(f"checkpoint {path} is a {meta.get('env_id')} run, not {robot.env_id}; "
                       f"move or delete {folder}")
    changed = {k: (v, meta["config"].get(k)) for k, v in asdict(config).items()
               if k != "total_steps" and meta["config"].get(k) != v}
    if changed:
        raise DTPError(f"checkpoint {path} was trained with other settings ({changed}, ours vs stored); "
                       f"move or delete {folder} to start a run with these")
    if meta.get("seed") != seed:
        raise DTPError(f"checkpoint {path} is a run of seed {meta.get('seed')}, not {seed}; "
                       f"resume it with --seed {meta.get('seed')} (or without --seed)")
    step = int(meta["counters"]["step"])
    if step > config.total_steps:
        raise DTPError(f"checkpoint {path} is at step {step} already, beyond --steps {config.total_steps}; "
                       f"pass --steps {step} or more")
    return meta


def _running_pid(folder):
    """The pid in ``folder/pid`` if that process is alive and not this one, else None."""
    try:
        pid = int((Path(folder) / "pid").read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return None
    if pid == os.getpid():
        return None
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return None
    except PermissionError:
        return pid
    return pid


@contextlib.contextmanager
def _exclusive(folder):
    """Hold ``folder/.lock`` for the run; refuse at once if another process holds it."""
    import fcntl

    folder.mkdir(parents=True, exist_ok=True)
    with open(folder / ".lock", "w") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise DTPError(f"another process is training in {folder}; wait for it to finish") from None
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def train(robot, total_steps=None, seed=None, resume=False, progress=True):
    """Train robot ``robot``'s SAC demonstrator, or resume its run.

    Parameters
    ----------
    robot : str, one of :data:`ROBOTS`
    total_steps : int >= 1, optional
        Env steps of the whole run (default: the robot's 1,000,000).
    seed : int >= 0, optional
        Default: the robot's seed (0). A resumed run keeps the seed it started with.
    resume : bool
        Continue the checkpoint in :func:`checkpoint_dir`; without it, an
        existing checkpoint is refused rather than replaced.
    progress : bool
        Show a progress bar.

    Returns
    -------
    dict, :func:`status` of the run once training stops.

    Raises
    ------
    InvalidInputError, DTPError, CorruptFileError
        Before anything is written, for any of the refusals in the module docstring.
    """
    spec = _robot(robot)
    if total_steps is not None:
        _check_int(total_steps, "--steps (total_steps)", low=1)
    if seed is not None:
        _check_int(seed, "--seed (seed)", low=0, high=MAX_SEED)
    if not isinstance(resume, bool):
        raise InvalidInputError(f"resume must be True or False (got {resume!r})")
    if not isinstance(progress, bool):
        raise InvalidInputError(f"progress must be True or False (got {progress!r})")
    config = spec.config if total_steps is None else replace(spec.config, total_steps=total_steps)
    seed = spec.seed if seed is None else seed
    folder = checkpoint_dir(robot)
    checkpoint = folder / "checkpoint.npz"
    if checkpoint.exists() and not resume:
        raise DTPError(f"{folder} holds a {robot} run already; pass --resume to continue it, "
                       f"or delete that folder to start afresh")
    if resume and not checkpoint.exists():
        raise DTPError(f"--resume: there is no checkpoint in {folder}; start the run without --resume")
    if resume:
        _check_resumable(checkpoint, spec, config, seed)
    pid = _running_pid(folder)
    if pid is not None:
        raise DTPError(f"process {pid} is training in {folder} (its pid file says so); wait for it, "
                       f"or delete {folder / 'pid'} if that process is not a training")

    from .sac import train_sac

    with _exclusive(folder):
        train_sac(spec.env_id, config, seed, folder, progress=progress)
    return status(robot)


def status(robot):
    """Where robot ``robot``'s SAC run stands: steps, episodes and its last evaluation (None without a run)."""
    spec = _robot(robot)
    folder = checkpoint_dir(robot)
    checkpoint = folder / "checkpoint.npz"
    if not checkpoint.exists():
        return None
    meta = checkpoint_meta(checkpoint)
    summary = {"robot": robot, "env_id": spec.env_id, "method": "SAC", "seed": meta.get("seed"),
               "checkpoint": str(checkpoint), "step": int(meta["counters"]["step"]),
               "total_steps": meta["config"].get("total_steps"), "episodes": meta["counters"].get("episodes"),
               "target_return": spec.target}
    curve = folder / "curve.csv"
    if curve.exists():
        with open(curve, newline="") as handle:
            rows = list(csv.DictReader(handle))
        if rows:
            summary["last_eval"] = {"step": int(rows[-1]["step"]), "return_mean": float(rows[-1]["eval_return_mean"])}
    return summary
