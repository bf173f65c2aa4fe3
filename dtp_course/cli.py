"""The ``dtp-course`` command line.

    dtp-course datasets list
    dtp-course datasets make ID [--overwrite]
    dtp-course train rwdtp|rcdtp ID --out FILE [--n-estimators K] [--max-depth D] [--gamma G] [--p P] [--seed S]
    dtp-course evaluate FILE [--dataset ID] [--episodes N] [--seed S] [--target-return R]
    dtp-course demonstrators train hopper|halfcheetah|walker2d [--steps N] [--seed S] [--resume]
    dtp-course demonstrators export ROBOT
    dtp-course demonstrators show ROBOT
    dtp-course reproduce GRID [--seeds 0 1 2 3 4] [--out CSV] [--algorithm ...] [--dataset ...]

Every command checks all of its arguments before it does any work. A user
error (a bad argument, a missing or unwritable file, a refused operation) is
one line ``dtp-course: error: ...`` on stderr and exit status 2; Ctrl-C is
``dtp-course: interrupted`` and 130, SIGTERM ``dtp-course: terminated`` and
143, both after the clean-ups (no half-written dataset or staging folder is
left). Nothing heavy is imported before the arguments are parsed, so
``dtp-course --help`` is fast.
"""

import argparse
import json
import math
import os
import signal
import sys
import tempfile
import threading
from pathlib import Path

from .errors import DTPError

# Choices for argparse, kept here so that parsing imports nothing heavy; tests check them against
# dtp_course.demonstrators.sac_robots.ROBOTS, dtp_course.demonstrators.locomotion.ROBOTS and
# dtp_course.experiments.GRIDS.
ROBOT_NAMES = ("halfcheetah", "hopper", "walker2d")
HAND_ROBOT_NAMES = ("pen",)   # dtp_course.demonstrators.sac_robots.HAND_ROBOTS: SAC training only
GRID_NAMES = ("adroit", "adroit-test", "adroit-validation", "delayed", "delayed-test", "iql", "iql-noise-test",
              "iql-test", "kitchen", "kitchen-mixed", "kitchen-test", "kitchen-validation", "maze2d", "maze2d-test",
              "maze2d-v1-test", "maze2d-v1-validation", "maze2d-validation", "p-sweep", "p-sweep-test",
              "racecar-test", "racecar-validation", "return-conditioning", "table1", "table1-size-validation",
              "table1-test", "table1-validation", "trees", "trees-test")
TREE_DEFAULTS = {"rwdtp": {"n_estimators": 100, "max_depth": 11}, "rcdtp": {"n_estimators": 1000, "max_depth": 6}}


class UsageError(DTPError):
    """A command line argparse refused (unknown option, bad value, missing argument)."""


class Terminated(BaseException):
    """Raised by the SIGTERM handler so that ``finally:`` clean-ups run (a BaseException: nothing swallows it)."""


def _progress():
    """Progress bars only on a terminal: a log file or a pipe gets no carriage-return noise."""
    return sys.stderr.isatty()


# ----------------------------------------------------------------------------- argument types

def _int(low):
    def parse(text):
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"must be {'a positive integer' if low == 1 else f'>= {low}'} "
                                             f"(got {value})")
        return value

    parse.__name__ = "positive integer" if low == 1 else "integer"
    return parse


def _finite_float(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number (got {text})")
    return value


_finite_float.__name__ = "number"


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line (raised as :class:`UsageError`, printed by :func:`main`)."""

    def error(self, message):
        raise UsageError(f"{message} (see `{self.prog} --help`)")


# ----------------------------------------------------------------------------- checks before work

def _check_writable_file(path, option):
    """``path`` can be written: its folder exists and takes files, and it is not a folder itself."""
    path = Path(path)
    folder = path.parent
    if path.is_dir():
        raise DTPError(f"{option} {path} is a folder; give a file name inside it")
    if not folder.is_dir():
        raise DTPError(f"{option} {path}: folder {folder} does not exist; create it first or choose another path")
    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=f".{path.name}.", suffix=".check"):
            pass
    except OSError as error:
        raise DTPError(f"{option} {path}: cannot write to folder {folder} ({error.strerror}); "
                       "choose another path") from None


def _dataset_env(dataset_id):
    """The env id of dataset ``dataset_id`` without making it: from disk, else from our recipe; None if unknown."""
    from .store import _check_id, _recipe, is_on_disk

    _check_id(dataset_id)
    if is_on_disk(dataset_id):
        return None  # known only by loading it (cheap: it is on disk)
    recipe = _recipe(dataset_id)
    return recipe.env_id if recipe is not None else None


# ----------------------------------------------------------------------------- commands

def _datasets_list(args):
    from .config import datasets_root
    from .recipes import recipes
    from .store import is_on_disk, known_ids, list_datasets

    root = datasets_root()
    ours = set(known_ids())
    print(f"datasets in {root}")
    for dataset_id in list_datasets():
        status = "on disk" if is_on_disk(dataset_id) else "made on first use"
        recipe = recipes().get(dataset_id)
        if status != "on disk" and recipe is not None and recipe.missing():
            status = f"needs {recipe.missing()[0].name}"
        source = "dtp-course" if dataset_id in ours else "minari"
        print(f"  {dataset_id:40s} {status:18s} {source}")


def _datasets_make(args):
    from .store import load_dataset, make_dataset

    path = make_dataset(args.dataset_id, overwrite=args.overwrite, progress=_progress())
    print(load_dataset(args.dataset_id, progress=False))
    print(f"written to {path}")


def _datasets_describe(args):
    from .experiments import describe_datasets
    from .store import load_dataset

    if args.out:
        _check_writable_file(Path(args.out), "--out")
    table = describe_datasets(load_dataset(dataset_id, progress=_progress()) for dataset_id in args.dataset_ids)
    print(table.drop(columns=["ref_min_score", "ref_max_score"]).round(1).to_string(index=False))
    if args.out:
        from .atomic import atomic_target

        with atomic_target(Path(args.out)) as tmp:
            table.round(3).to_csv(tmp, index=False)
        print(f"written to {args.out}")


def build_policy(algorithm, n_estimators=None, max_depth=None, gamma=1.0, p=1.0, seed=0, verbose=False):
    """The policy ``dtp-course train`` fits, with its hyperparameters checked (``_check_params``).

    ``n_estimators`` and ``max_depth`` default to the algorithm's own (RWDTP 100 and 11, RCDTP 1000 and 6)
    only when None: 0 is refused, not replaced.
    """
    from .errors import InvalidInputError
    from .policies import RCDTP, RWDTP

    defaults = TREE_DEFAULTS[algorithm]
    trees = {"n_estimators": defaults["n_estimators"] if n_estimators is None else n_estimators,
             "max_depth": defaults["max_depth"] if max_depth is None else max_depth}
    if algorithm == "rwdtp":
        policy = RWDTP(gamma=gamma, p=p, seed=seed, verbose=verbose, **trees)
    else:
        if gamma != 1.0 or p != 1.0:
            raise InvalidInputError("--gamma and --p are RWDTP's; RCDTP conditions on the undiscounted "
                                    "return-to-go instead (drop them, or train rwdtp)")
        policy = RCDTP(seed=seed, verbose=verbose, **trees)
    policy._check_params()
    return policy


def _train(args):
    from .store import _check_id

    policy = build_policy(args.algorithm, args.n_estimators, args.max_depth, args.gamma, args.p, args.seed,
                          verbose=_progress())
    _check_writable_file(args.out, "--out")
    _check_id(args.dataset_id)

    from .store import load_dataset

    dataset = load_dataset(args.dataset_id, progress=_progress())
    policy.fit(dataset)
    policy.save(args.out)
    print(json.dumps({"train/fit_seconds": round(policy.fit_time_, 3), "policy": args.out}))


def _evaluate(args):
    from .errors import InvalidInputError
    from .evaluation import check_arguments, evaluate
    from .policies import RCDTP, load_policy

    check_arguments(args.episodes, args.seed, args.target_return, progress=_progress())
    policy = load_policy(args.policy_file)
    if args.target_return is not None and not isinstance(policy, RCDTP):
        raise InvalidInputError(f"--target-return is for RCDTP policies; {args.policy_file} holds a "
                                f"{type(policy).__name__}, which has no target (drop the option)")
    dataset_id = args.dataset or policy.dataset_id_
    env_id = _dataset_env(dataset_id)
    if env_id is not None:  # one of ours, not made yet: refuse another env's before making it
        policy.check_env(env_id)

    from .store import load_dataset

    target = load_dataset(dataset_id, progress=_progress())
    policy.check_env(target.env_id)
    result = evaluate(policy, target, episodes=args.episodes, seed=args.seed, target_return=args.target_return,
                      progress=_progress())
    print(json.dumps(result.to_dict()))


def _demonstrators_train(args):
    from .demonstrators import sac_robots

    summary = sac_robots.train(args.robot, total_steps=args.steps, seed=args.seed, resume=args.resume,
                               progress=_progress())
    print(json.dumps(summary, indent=2))
    print(f"checkpoints in {sac_robots.checkpoint_dir(args.robot)}")


def _demonstrators_export(args):
    from .demonstrators import sac_robots

    summary = sac_robots.export(args.robot)
    print(json.dumps(summary, indent=2))


def _demonstrators_show(args):
    from .demonstrators import locomotion, sac_robots

    path = locomotion.run_path(args.robot).with_suffix(".json")
    sac = sac_robots.status(args.robot)
    if not path.exists() and sac is None:
        raise DTPError(f"{path} is missing, and {args.robot} has no SAC run: "
                       f"run `dtp-course demonstrators train {args.robot}`")
    if path.exists():
        print(path.read_text(), end="")
    if sac is not None:
        print(json.dumps({"sac": sac}, indent=2))


def _reproduce(args):
    from . import experiments
    from .experiments.grid import row_key

    make_cells, filename = experiments.grids.GRIDS[args.grid]
    out = Path(args.out) if args.out else experiments.results_dir() / filename
    if out.is_dir():
        raise DTPError(f"--out {out} is a folder; give a CSV file name")
    cells = [cell for cell in make_cells(args.seeds)
             if (not args.algorithm or cell["algorithm"] in args.algorithm)
             and (not args.dataset or any(part in cell["dataset_id"] for part in args.dataset))]
    if not cells:
        raise DTPError("no cells left after --algorithm/--dataset: check the spelling")
    if args.status:                      # reads only: no folder made, nothing written
        _print_status(cells, experiments.grid.read_rows(out), out)
        return
    out.parent.mkdir(parents=True, exist_ok=True)
    _check_writable_file(out, "--out")
    done = {row.get("key") for row in experiments.grid.read_rows(out)}
    todo = sum(row_key(cell) not in done for cell in cells)
    on_stale = "recompute" if args.recompute_stale else "refuse"
    if todo and (args.workers or args.scheduler):
        frame = _reproduce_on_cluster(args, cells, out, on_stale)
    else:
        frame = experiments.run_grid(cells, out, progress=_progress(), on_stale=on_stale)
    if not todo:
        print(f"nothing left to do: the {len(cells)} cells are all in {out}")
    if len(frame):
        by = ("dataset_id", "algorithm") + tuple(k for k in ("track", "target", "episode_steps") if k in frame)
        print(experiments.summarize(frame, by=by).to_string(index=False))
    print(f"rows in {out}")


def _print_status(cells, rows, out):
    """Cells done and left per (dataset, algorithm) of one grid (``rows``: the CSV's), and the median fit seconds
    of the grid's rows so far."""
    import pandas as pd

    from .experiments.grid import row_key

    keys = [row_key(cell) for cell in cells]
    wanted = set(keys)
    mine = [row for row in rows if row.get("key") in wanted]
    done = {row["key"] for row in mine}
    table = pd.DataFrame({"dataset_id": [c["dataset_id"] for c in cells], "algorithm": [c["algorithm"] for c in cells],
                          "done": [key in done for key in keys]})
    counts = table.groupby(["dataset_id", "algorithm"], sort=False)["done"].agg(done="sum", cells="size")
    counts["left"] = counts["cells"] - counts["done"]
    print(counts.reset_index().to_string(index=False))
    seconds = pd.to_numeric(pd.Series([row.get("fit_seconds") for row in mine]), errors="coerce").median()
    print(f"{int(counts['done'].sum())} of {len(cells)} cells done, {int(counts['left'].sum())} left, in {out}"
          + (f"; median fit {seconds:.0f} s per row so far" if pd.notna(seconds) else ""))


def _reproduce_on_cluster(args, cells, out, on_stale):
    """The grid on a Dask cluster: a LocalCluster of --workers single-thread processes, or --scheduler's."""
    from . import experiments
    from .experiments.distributed import connect, local_cluster

    if args.scheduler:
        client, cluster = connect(args.scheduler), None
    else:
        from distributed import Client

        cluster = local_cluster(args.workers)
        client = Client(cluster)
    try:
        print(f"Dask dashboard: {client.dashboard_link}" if client.dashboard_link else "Dask: no dashboard",
              flush=True)
        return experiments.run_grid(cells, out, progress=_progress(), on_stale=on_stale, client=client)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


# ----------------------------------------------------------------------------- the parser

def build_parser():
    """The argument parser (imports nothing heavy)."""
    parser = Parser(prog="dtp-course", description="Decision tree policies for offline RL.")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    datasets = commands.add_parser("datasets", help="list or make offline datasets")
    datasets_commands = datasets.add_subparsers(dest="datasets_command", required=True, metavar="COMMAND")
    datasets_commands.add_parser("list", help="ids that can be loaded or made").set_defaults(run=_datasets_list)
    make = datasets_commands.add_parser("make", help="generate one of this project's datasets")
    make.add_argument("dataset_id", help="namespace/name-v0, e.g. dtp/cartpole/medium-v0")
    make.add_argument("--overwrite", action="store_true", help="regenerate even if it exists")
    make.set_defaults(run=_datasets_make)
    describe = datasets_commands.add_parser(
        "describe", help="steps, episodes, episode returns and both score scales of datasets (made if missing)")
    describe.add_argument("dataset_ids", nargs="+", metavar="dataset_id")
    describe.add_argument("--out", help="also write the table to this CSV")
    describe.set_defaults(run=_datasets_describe)

    train = commands.add_parser("train", help="fit a tree policy and save it to one file")
    train.add_argument("algorithm", choices=["rwdtp", "rcdtp"])
    train.add_argument("dataset_id")
    train.add_argument("--out", required=True, help="policy file to write (JSON); its folder must exist")
    train.add_argument("--n-estimators", type=_int(1), help="trees K (default 100 RWDTP, 1000 RCDTP)")
    train.add_argument("--max-depth", type=_int(1), help="depth D (default 11 RWDTP, 6 RCDTP)")
    train.add_argument("--gamma", type=_finite_float, default=1.0, help="RWDTP discount in (0, 1] (default 1)")
    train.add_argument("--p", type=_finite_float, default=1.0, help="RWDTP return power >= 0 (default 1; 0 = BC)")
    train.add_argument("--seed", type=_int(0), default=0)
    train.set_defaults(run=_train)

    evaluate = commands.add_parser("evaluate", help="score a saved policy in its environment")
    evaluate.add_argument("policy_file")
    evaluate.add_argument("--dataset", help="dataset whose env and reference scores to use (default: the training one)")
    evaluate.add_argument("--episodes", type=_int(1), default=10)
    evaluate.add_argument("--seed", type=_int(0), default=0)
    evaluate.add_argument("--target-return", type=_finite_float,
                          help="RCDTP starting target (default: best return in data)")
    evaluate.set_defaults(run=_evaluate)

    demonstrators = commands.add_parser("demonstrators", help="train the SAC demonstrators, show a robot's runs")
    demonstrators_commands = demonstrators.add_subparsers(dest="demonstrators_command", required=True,
                                                          metavar="COMMAND")
    train_demo = demonstrators_commands.add_parser(
        "train", help="train (or resume) one robot's SAC run into data/checkpoints/<robot>-sac")
    train_demo.add_argument("robot", choices=ROBOT_NAMES + HAND_ROBOT_NAMES)
    train_demo.add_argument("--steps", type=_int(1), help="env steps of the whole run (default 1,000,000)")
    train_demo.add_argument("--seed", type=_int(0), help="seed (default 0; a resumed run keeps its own)")
    train_demo.add_argument("--resume", action="store_true", help="continue the run's checkpoint")
    train_demo.set_defaults(run=_demonstrators_train)
    export_demo = demonstrators_commands.add_parser(
        "export", help="choose a SAC run's expert and medium actors and write the files its v1 datasets are made "
                       "from (data/demonstrators/<robot>-sac*)")
    export_demo.add_argument("robot", choices=ROBOT_NAMES)
    export_demo.set_defaults(run=_demonstrators_export)
    show = demonstrators_commands.add_parser("show", help="print a robot's ARS summary and its SAC run's state")
    show.add_argument("robot", choices=ROBOT_NAMES)
    show.set_defaults(run=_demonstrators_show)

    reproduce = commands.add_parser("reproduce", help="run a paper experiment grid into a CSV (resumable)")
    reproduce.add_argument("grid", choices=GRID_NAMES)
    reproduce.add_argument("--seeds", type=_int(0), nargs="+", default=[0, 1, 2, 3, 4],
                           help="seeds of the cells; for the -test grids and return-conditioning the fits (0 = the "
                                "stored data, k = bootstrap resample k); the -validation grids and kitchen-mixed "
                                "ignore them")
    reproduce.add_argument("--out", help="CSV to append to (default results/<grid>.csv)")
    reproduce.add_argument("--algorithm", nargs="+", help="only these algorithms (rwdtp, rcdtp, dtp-bc)")
    reproduce.add_argument("--dataset", nargs="+", help="only datasets whose id contains one of these")
    cluster = reproduce.add_mutually_exclusive_group()
    cluster.add_argument("--workers", type=_int(1), help="run on a Dask LocalCluster of N single-thread workers")
    cluster.add_argument("--scheduler", help="run on the Dask cluster whose scheduler is at ADDRESS "
                                             "(e.g. tcp://host:8786)")
    reproduce.add_argument("--recompute-stale", action="store_true",
                           help="recompute rows made on other data than the datasets now give (old rows move to "
                                "<name>_stale.csv) instead of refusing")
    reproduce.add_argument("--status", action="store_true",
                           help="print the cells done and left per dataset and algorithm, and run nothing (a row "
                                "made on other data than the datasets now give counts as done here; a run refuses "
                                "it, see --recompute-stale)")
    reproduce.set_defaults(run=_reproduce)
    return parser


# ----------------------------------------------------------------------------- main

def _message(error):
    """One line: the first line of the message, or the OSError's reason and file."""
    if isinstance(error, OSError) and not isinstance(error, DTPError) and error.strerror:
        text = error.strerror + (f": {error.filename}" if error.filename else "")
    else:
        text = str(error)
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    return lines[0] if lines else type(error).__name__


def _quiet_third_party():
    """gymnasium-robotics prints a notice about its Adroit v1 rewards to stderr when first imported (every
    command that reads the recipes imports it); the command line keeps stderr for its own one-line messages."""
    try:
        from farama_notifications import notifications
    except ImportError:
        return
    notifications.pop("gymnasium_robotics", None)


def _stop_on_signal(exception):
    def handler(signum, frame):
        # Clean-ups run from now on: a second Ctrl-C or SIGTERM must not interrupt them.
        for other in (signal.SIGINT, signal.SIGTERM):
            if signal.getsignal(other) is not signal.SIG_IGN:
                signal.signal(other, signal.SIG_IGN)
        raise exception()

    return handler


def main(argv=None):
    """Run the command line ``argv`` (default ``sys.argv[1:]``); returns the exit status.

    0 on success, 2 for a user error (one line on stderr), 130 after SIGINT (Ctrl-C), 143 after SIGTERM.
    """
    handlers = {}
    if threading.current_thread() is threading.main_thread():
        # Only where the signal has its default behaviour: a SIG_IGN inherited (nohup, a background job) stays.
        for signum, default, exception in ((signal.SIGINT, signal.default_int_handler, KeyboardInterrupt),
                                           (signal.SIGTERM, signal.SIG_DFL, Terminated)):
            if signal.getsignal(signum) is default:
                handlers[signum] = signal.signal(signum, _stop_on_signal(exception))
    try:
        try:
            args = build_parser().parse_args(argv)
        except SystemExit as done:  # --help
            return done.code if isinstance(done.code, int) else 0
        _quiet_third_party()
        args.run(args)
        return 0
    except KeyboardInterrupt:
        print("dtp-course: interrupted", file=sys.stderr)
        return 130
    except Terminated:
        print("dtp-course: terminated", file=sys.stderr)
        return 143
    except BrokenPipeError:  # `dtp-course datasets list | head`: the reader left
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 2
    except (DTPError, OSError) as error:
        print(f"dtp-course: error: {_message(error)}", file=sys.stderr)
        return 2
    finally:
        for signum, previous in handlers.items():
            signal.signal(signum, previous if previous is not None else signal.SIG_DFL)


if __name__ == "__main__":
    sys.exit(main())
