"""The ``dtp-course`` command line.

    dtp-course datasets list
    dtp-course datasets make ID [--overwrite]
    dtp-course train rwdtp|rcdtp ID --out FILE [--n-estimators K] [--max-depth D] [--gamma G] [--p P] [--seed S]
    dtp-course evaluate FILE [--dataset ID] [--episodes N] [--seed S] [--target-return R]
    dtp-course demonstrators train hopper|halfcheetah|walker2d [--steps N] [--seed S]
    dtp-course demonstrators show ROBOT
    dtp-course reproduce table1|delayed|p-sweep|trees|adroit [--seeds 0 1 2 3 4] [--out CSV]
"""

import argparse
import json
import sys

from .config import datasets_root
from .errors import DTPError


def _datasets_list(args):
    from .store import is_on_disk, known_ids, list_datasets

    root = datasets_root()
    ours = set(known_ids())
    print(f"datasets in {root}")
    for dataset_id in list_datasets():
        status = "on disk" if is_on_disk(dataset_id) else "made on first use"
        source = "dtp-course" if dataset_id in ours else "minari"
        print(f"  {dataset_id:40s} {status:18s} {source}")


def _datasets_make(args):
    from .store import load_dataset, make_dataset

    path = make_dataset(args.dataset_id, overwrite=args.overwrite)
    print(load_dataset(args.dataset_id))
    print(f"written to {path}")


def _train(args):
    from .store import load_dataset
    from .policies import RCDTP, RWDTP

    dataset = load_dataset(args.dataset_id)
    if args.algorithm == "rwdtp":
        policy = RWDTP(gamma=args.gamma, p=args.p, n_estimators=args.n_estimators or 100,
                       max_depth=args.max_depth or 11, seed=args.seed)
    else:
        policy = RCDTP(n_estimators=args.n_estimators or 1000, max_depth=args.max_depth or 6, seed=args.seed)
    policy.fit(dataset)
    policy.save(args.out)
    print(json.dumps({"train/fit_seconds": round(policy.fit_time_, 3), "policy": args.out}))


def _evaluate(args):
    from .store import load_dataset
    from .evaluate import evaluate
    from .policies import load_policy

    policy = load_policy(args.policy_file)
    target = load_dataset(args.dataset or policy.dataset_id_)
    result = evaluate(policy, target, episodes=args.episodes, seed=args.seed, target_return=args.target_return)
    print(json.dumps(result.to_dict()))


def _demonstrators_train(args):
    from .demonstrators import locomotion

    summary = locomotion.train(args.robot, total_steps=args.steps, seed=args.seed)
    print(json.dumps(summary, indent=2))
    print(f"written to {locomotion.run_path(args.robot)}")


def _demonstrators_show(args):
    from .demonstrators import locomotion

    path = locomotion.run_path(args.robot).with_suffix(".json")
    if not path.exists():
        raise DTPError(f"{path} is missing: run `dtp-course demonstrators train {args.robot}`")
    print(path.read_text())


def _reproduce(args):
    from . import experiments

    make_cells, filename = experiments.GRIDS[args.grid]
    out = args.out or experiments.results_dir() / filename
    cells = [cell for cell in make_cells(args.seeds)
             if (not args.algorithm or cell["algorithm"] in args.algorithm)
             and (not args.dataset or any(part in cell["dataset_id"] for part in args.dataset))]
    if not cells:
        raise DTPError("no cells left after --algorithm/--dataset: check the spelling")
    frame = experiments.run_grid(cells, out)
    print(experiments.summarize(frame).to_string(index=False))
    print(f"rows in {out}")


def build_parser():
    parser = argparse.ArgumentParser(prog="dtp-course", description="Decision tree policies for offline RL.")
    commands = parser.add_subparsers(dest="command", required=True)

    datasets = commands.add_parser("datasets", help="list or make offline datasets")
    datasets_commands = datasets.add_subparsers(dest="datasets_command", required=True)
    datasets_commands.add_parser("list", help="ids that can be loaded or made").set_defaults(run=_datasets_list)
    make = datasets_commands.add_parser("make", help="generate one of this project's datasets")
    make.add_argument("dataset_id")
    make.add_argument("--overwrite", action="store_true", help="regenerate even if it exists")
    make.set_defaults(run=_datasets_make)

    train = commands.add_parser("train", help="fit a tree policy and save it to one file")
    train.add_argument("algorithm", choices=["rwdtp", "rcdtp"])
    train.add_argument("dataset_id")
    train.add_argument("--out", required=True, help="policy file to write (JSON)")
    train.add_argument("--n-estimators", type=int, help="trees K (default 100 RWDTP, 1000 RCDTP)")
    train.add_argument("--max-depth", type=int, help="depth D (default 11 RWDTP, 6 RCDTP)")
    train.add_argument("--gamma", type=float, default=1.0, help="RWDTP discount (default 1)")
    train.add_argument("--p", type=float, default=1.0, help="RWDTP return power (default 1; 0 = BC)")
    train.add_argument("--seed", type=int, default=0)
    train.set_defaults(run=_train)

    evaluate = commands.add_parser("evaluate", help="score a saved policy in its environment")
    evaluate.add_argument("policy_file")
    evaluate.add_argument("--dataset", help="dataset whose env and reference scores to use (default: the training one)")
    evaluate.add_argument("--episodes", type=int, default=10)
    evaluate.add_argument("--seed", type=int, default=0)
    evaluate.add_argument("--target-return", type=float, help="RCDTP starting target (default: best return in data)")
    evaluate.set_defaults(run=_evaluate)

    from .demonstrators.locomotion import ROBOTS

    demonstrators = commands.add_parser("demonstrators", help="train or show the MuJoCo demonstrators (ARS)")
    demonstrators_commands = demonstrators.add_subparsers(dest="demonstrators_command", required=True)
    train_demo = demonstrators_commands.add_parser("train", help="train one robot's ARS run (one core, minutes)")
    train_demo.add_argument("robot", choices=sorted(ROBOTS))
    train_demo.add_argument("--steps", type=int, help="env-step budget (default: the robot's own)")
    train_demo.add_argument("--seed", type=int, help="seed (default: the robot's own)")
    train_demo.set_defaults(run=_demonstrators_train)
    show = demonstrators_commands.add_parser("show", help="print a robot's training summary")
    show.add_argument("robot", choices=sorted(ROBOTS))
    show.set_defaults(run=_demonstrators_show)

    from .experiments.grids import GRIDS

    reproduce = commands.add_parser("reproduce", help="run a paper experiment grid into a CSV (resumable)")
    reproduce.add_argument("grid", choices=sorted(GRIDS))
    reproduce.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    reproduce.add_argument("--out", help="CSV to append to (default results/<grid>.csv)")
    reproduce.add_argument("--algorithm", nargs="+", help="only these algorithms (rwdtp, rcdtp, dtp-bc)")
    reproduce.add_argument("--dataset", nargs="+", help="only datasets whose id contains one of these")
    reproduce.set_defaults(run=_reproduce)
    return parser


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        args.run(args)
    except DTPError as error:
        print(f"dtp-course: error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
