"""The cells of each experiment grid (``dtp-course reproduce GRID``), and where each grid's CSV lives.

The first eight are the earlier grids, superseded by the held-out protocol below and kept so their CSVs can be
rerun (no lesson reads them for a result): a tree cell's "seeds" re-evaluate one fit on other blocks of episodes,
settings were chosen on reported episodes, and the locomotion ones play the v0 sets of the linear ARS demonstrators.

    table1   both policies on the twelve locomotion datasets       -> results/table1.csv
    delayed  hopper with all reward at the episode's last step     -> results/delayed_rewards.csv
    p-sweep  RWDTP's return power p on walker2d                    -> results/p_sweep.csv
    trees    RWDTP's trees K x depth D on walker2d medium-replay   -> results/trees_sweep.csv
    iql      trees with an IQL critic choosing among actions       -> results/iql_guided.csv
    maze2d   trees against %BC and DT on the three mazes           -> results/maze2d.csv
    adroit   both policies on the four Adroit expert sets          -> results/adroit.csv
    kitchen  both policies on complete, partial and mixed          -> results/kitchen.csv

The held-out protocol on the SAC-made locomotion sets (v1; :mod:`.protocol`):

    table1-validation  candidates of both policies, validation block  -> results/table1_validation.csv
    table1-size-validation  a smaller and a larger K x D than the paper's, at that choice,
                       the same validation block                   -> results/table1_size_validation.csv
    table1-test        the chosen settings, 3 fits, test block         -> results/table1_test.csv
    iql-test           those settings with and without an IQL critic   -> results/iql_test.csv
    iql-noise-test     its control: one sample, nothing to choose       -> results/iql_noise_test.csv
    delayed-test       those settings on hopper, rewards delayed or not -> results/delayed_test.csv
    p-sweep-test       RWDTP's p on walker2d, 3 fits, test block        -> results/p_sweep_test.csv
    trees-test         RWDTP's K x D on walker2d medium-replay          -> results/trees_test.csv

and on the racecar (trained on one track, tested on all four):

    racecar-validation  candidates of both policies, training track   -> results/racecar_validation.csv
    racecar-test        the chosen settings, DTP-BC and DT; 3 fits,    -> results/racecar_test.csv
                        50 test episodes on every track

and the same pair on maze2d at D4RL's sizes (maze2d-validation, maze2d-test, with %BC and DT; v2, cut as D4RL's
script cuts its stream; maze2d-v1-validation and maze2d-v1-test: the fixed-length cut, trees only), on the kitchen
(kitchen-validation, kitchen-test) and on Adroit door, hammer, relocate and pen (v1, from its SAC actor)
(adroit-validation, adroit-test).
Two more grids choose nothing:

    return-conditioning  RCDTP and DT asked for a sweep of start targets on the v1 medium-replay sets
                         (3 fits, test block)                          -> results/return_conditioning.csv
    kitchen-mixed        why the trees failed on kitchen mixed: three definitions of the data, validation
                         block only (it explains; it reports nothing)  -> results/kitchen_mixed.csv
"""

from . import settings as S

ROBOTS = ("halfcheetah", "hopper", "walker2d")
KINDS = ("medium", "medium-replay", "medium-expert", "expert")
ADROIT_TASKS = ("door", "hammer", "relocate", "pen")
KITCHEN_KINDS = ("complete", "partial", "mixed")
MAZES = ("umaze", "medium", "large")


def _rcdtp_target(domain, algorithm):
    return {"target": domain.rcdtp_target} if algorithm == "rcdtp" and domain.rcdtp_target != "best" else {}


def table1_cells(seeds, robots=ROBOTS, kinds=KINDS, algorithms=("rwdtp", "rcdtp")):
    """The paper's Table 1: both policies on the twelve locomotion datasets."""
    return [{"dataset_id": f"dtp/{robot}/{kind}-v0", "algorithm": algorithm, "seed": seed,
             **_rcdtp_target(S.LOCOMOTION, algorithm)}
            for robot in robots for kind in kinds for seed in seeds for algorithm in algorithms]


def delayed_cells(seeds, kinds=KINDS, algorithms=("dtp-bc", "rwdtp", "rcdtp")):
    """The paper's delayed-reward test on the four hopper datasets (RCDTP starts as in Table 1)."""
    return [{"dataset_id": f"dtp/hopper/{kind}-v0", "algorithm": algorithm, "seed": seed, "rewards": rewards,
             **_rcdtp_target(S.LOCOMOTION, algorithm)}
            for kind in kinds for algorithm in algorithms
            for rewards in ("original", "delayed") for seed in seeds]


def p_sweep_cells(seeds, ps=(0, 1, 2, 4, 5), kinds=KINDS):
    """RWDTP on the four walker2d datasets against the return power p (p = 4 is Table 1's fit)."""
    return [{"dataset_id": f"dtp/walker2d/{kind}-v0", "algorithm": "rwdtp", "seed": seed, "p": float(p)}
            for kind in kinds for p in ps for seed in seeds]


def trees_sweep_cells(seeds, n_estimators=(25, 50, 100, 200), max_depths=(4, 7, 11, 14)):
    """RWDTP on walker2d medium-replay against the number of trees K and their depth D."""
    return [{"dataset_id": "dtp/walker2d/medium-replay-v0", "algorithm": "rwdtp", "seed": seed,
             "n_estimators": k, "max_depth": d}
            for k in n_estimators for d in max_depths for seed in seeds]


def iql_cells(seeds, robots=ROBOTS, kinds=("medium", "medium-replay"),
              algorithms=("rwdtp", "rwdtp+iql", "rcdtp", "rcdtp+iql", "iql")):
    """The appendix's critic-guided trees on the non-expert locomotion sets."""
    return [{"dataset_id": f"dtp/{robot}/{kind}-v0", "algorithm": algorithm, "seed": seed}
            for robot in robots for kind in kinds for seed in seeds for algorithm in algorithms]


def maze2d_cells(seeds, mazes=MAZES, bc_fractions=(0.1, 0.5, 1.0), with_dt=True):
    """Tree policies against behaviour cloning on the three mazes (DTP-BC carries RWDTP's settings, p set to 0)."""
    cells = []
    for maze in mazes:
        dataset_id = f"dtp/maze2d/{maze}-v0"
        rwdtp = {**S.MAZE2D.rwdtp, **S.MAZE2D.rwdtp_per_task.get(maze, {})}
        for seed in seeds:
            cells += [{"dataset_id": dataset_id, "algorithm": "rwdtp", "seed": seed, **rwdtp},
                      {"dataset_id": dataset_id, "algorithm": "rcdtp", "seed": seed},
                      {"dataset_id": dataset_id, "algorithm": "dtp-bc", "seed": seed, **S.MAZE2D.rwdtp}]
            cells += [{"dataset_id": dataset_id, "algorithm": "bc", "seed": seed, "top": top} for top in bc_fractions]
            if with_dt:
                cells.append({"dataset_id": dataset_id, "algorithm": "dt", "seed": seed})
    return cells


def adroit_rwdtp_settings(task):
    """RWDTP overrides of an Adroit task (the domain's, then the task's own)."""
    return {**S.ADROIT.rwdtp, **S.ADROIT.rwdtp_per_task.get(task, {})}


def adroit_cells(seeds, tasks=ADROIT_TASKS, algorithms=("rwdtp", "rcdtp")):
    """Adroit expert-v0: both policies with :data:`dtp_course.experiments.settings.ADROIT`."""
    return [{"dataset_id": f"dtp/{task}/expert-v0", "algorithm": algorithm, "seed": seed,
             **(adroit_rwdtp_settings(task) if algorithm == "rwdtp"
                else {**S.ADROIT.rcdtp, **_rcdtp_target(S.ADROIT, algorithm)})}
            for task in tasks for seed in seeds for algorithm in algorithms]


def kitchen_cells(seeds, kinds=KITCHEN_KINDS, algorithms=("rwdtp", "rcdtp")):
    """dtp/kitchen/{complete,partial,mixed}-v0: both tree policies, the paper's K and D, RWDTP with p = 1."""
    return [{"dataset_id": f"dtp/kitchen/{kind}-v0", "algorithm": algorithm, "seed": seed,
             **(S.KITCHEN.rwdtp if algorithm == "rwdtp" else S.KITCHEN.rcdtp)}
            for kind in kinds for seed in seeds for algorithm in algorithms]


def _protocol_grids(name, dataset_ids, base, rwdtp_candidates, rcdtp_targets=None, extra_test=None, chosen=None):
    """The two grids of the held-out protocol on one domain: ``<name>-validation`` and ``<name>-test``.

    ``base(dataset_id, algorithm)`` gives the domain's fixed settings; ``extra_test(fits)`` adds test cells
    beyond the tree policies (a neural baseline); ``chosen()``, if given, is the choice the test grid plays
    (default: ``<name>-validation``'s alone). Returns the two cell functions.
    """
    from .protocol import RCDTP_TARGETS, RWDTP_CANDIDATES

    targets = RCDTP_TARGETS if rcdtp_targets is None else rcdtp_targets
    candidates = RWDTP_CANDIDATES if rwdtp_candidates is None else rwdtp_candidates

    def validation(seeds=None):
        from .protocol import validation_cells

        return validation_cells(dataset_ids(), candidates, targets, base=base)

    def test(seeds=(0, 1, 2)):
        from .protocol import test_cells

        settings = chosen() if chosen else _chosen_on_validation(name, validation())
        return test_cells(settings, fits=tuple(seeds), base=base) + (extra_test(tuple(seeds)) if extra_test else [])

    validation.__doc__ = f"Candidate settings of both tree policies on {name}'s validation block (seeds unused)."
    test.__doc__ = (f"{name}: the settings chosen on validation, fitted on the data of each fit in ``seeds`` "
                    "(0: as stored, k: bootstrap resample k), on the test block.")
    return validation, test


def _locomotion_ids():
    from .protocol import locomotion_ids

    return locomotion_ids()


# The twelve v1 locomotion sets, with the protocol's own candidates and no fixed settings beyond the defaults.
# The test grid plays the choice of both validation stages (table1_chosen).
table1_validation_cells, table1_test_cells = _protocol_grids(
    "table1", _locomotion_ids, lambda dataset_id, algorithm: {}, None, chosen=lambda: table1_chosen())


def iql_test_cells(seeds=(0, 1, 2)):
    """The appendix's critic-guided trees under the protocol, on the six non-expert v1 sets: RWDTP and RCDTP
    with the settings of both validation stages (:func:`table1_chosen`), each alone and with an IQL critic
    choosing among actions sampled around its own (``S.GUIDED``, the paper's), and IQL alone; the critic trains for
    ``S.IQL_TEST_BUDGET`` (50,000 gradient steps); ``seeds`` are the fits, on the test block."""
    from .protocol import locomotion_ids

    chosen = table1_chosen()
    budget = S.iql_test_budget()
    critic = {"steps": budget.steps, "seconds": budget.seconds}
    cells = []
    for dataset_id in locomotion_ids(kinds=("medium", "medium-replay")):
        for fit in seeds:
            cell = {"dataset_id": dataset_id, "seed": 0, "block": "test", "fit": fit}
            for tree in ("rwdtp", "rcdtp"):
                cells += [{**cell, "algorithm": tree, **chosen[(dataset_id, tree)]},
                          {**cell, "algorithm": f"{tree}+iql", **chosen[(dataset_id, tree)], **critic}]
            cells.append({**cell, "algorithm": "iql", **critic})
    return cells


def iql_noise_test_cells(seeds=(0, 1, 2)):
    """The control of ``iql-test``: each of its guided cells with one sampled action (N = 1), so the critic has
    nothing to choose and the policy is its tree plus Gaussian noise of the same std. It reads back the tree and
    the critic ``iql-test`` fitted for that data and budget, so a cell costs its test episodes only. A guided cell
    above its control means the critic's pick beats a random one."""
    return [{**cell, "n_samples": 1} for cell in iql_test_cells(seeds) if cell["algorithm"].endswith("+iql")]


def _chosen_on_validation(name, validation_cells):
    """The settings chosen on ``<name>-validation``'s committed rows (raises until every cell has its row)."""
    from .grid import read_rows, results_dir
    from .protocol import choose

    rows = read_rows(results_dir() / GRIDS[f"{name}-validation"][1])
    return choose(rows, validation_cells, validation_grid=f"{name}-validation")


def table1_chosen():
    """``{(dataset_id, algorithm): overrides}``: what the locomotion grids play on the v1 sets. Stage 1
    (``table1-validation``) chooses gamma and p, or the start-target rule; stage 2 (``table1-size-validation``)
    keeps the paper's K and D unless a candidate size beats them beyond the noise (``protocol.choose_size``).
    Raises DTPError, naming the grid to run, until both stages have every row."""
    from .grid import read_rows, results_dir
    from .protocol import choose_size

    rows = [row for grid in ("table1-validation", "table1-size-validation")
            for row in read_rows(results_dir() / GRIDS[grid][1])]
    return choose_size(rows, _chosen_on_validation("table1", table1_validation_cells()))


def table1_size_validation_cells(seeds=None):
    """Stage 2 of ``table1-validation``: a smaller and a larger tree size than the paper's
    (``protocol.SIZE_CANDIDATES``) at the setting stage 1 chose, on the same validation block (seeds unused)."""
    from .protocol import size_cells

    return size_cells(_chosen_on_validation("table1", table1_validation_cells()))


def delayed_test_cells(seeds=(0, 1, 2)):
    """The delayed-reward test under the protocol on the four hopper v1 sets: DTP-BC, RWDTP and RCDTP with the
    settings of both validation stages (:func:`table1_chosen`; original rewards), fitted on the original and on
    the delayed rewards (all reward at the episode's last step); ``seeds`` are the fits, on the test block."""
    from .protocol import locomotion_ids, trees_size

    chosen = table1_chosen()
    cells = []
    for dataset_id in locomotion_ids(robots=("hopper",)):
        rwdtp = chosen[(dataset_id, "rwdtp")]
        settings = {"rwdtp": rwdtp, "dtp-bc": {"gamma": rwdtp.get("gamma", 1.0), **trees_size(rwdtp)},
                    "rcdtp": chosen[(dataset_id, "rcdtp")]}
        cells += [{"dataset_id": dataset_id, "seed": 0, "block": "test", "fit": fit, "algorithm": algorithm,
                   "rewards": rewards, **settings[algorithm]}
                  for algorithm in ("dtp-bc", "rwdtp", "rcdtp") for rewards in ("original", "delayed") for fit in seeds]
    return cells


def p_sweep_test_cells(seeds=(0, 1, 2), ps=(0, 1, 2, 4, 5)):
    """RWDTP (gamma = 1) on the four walker2d v1 sets against the return power p; ``seeds`` are the fits, on the
    test block (a sweep that chooses nothing)."""
    from .protocol import locomotion_ids

    return [{"dataset_id": dataset_id, "seed": 0, "block": "test", "fit": fit, "algorithm": "rwdtp",
             "gamma": 1.0, "p": float(p)}
            for dataset_id in locomotion_ids(robots=("walker2d",)) for p in ps for fit in seeds]


def trees_test_cells(seeds=(0, 1, 2), n_estimators=(25, 50, 100, 200), max_depths=(4, 7, 11, 14)):
    """RWDTP (gamma = 1, p = 4) on walker2d medium-replay-v1 against the number of trees K and their depth D;
    ``seeds`` are the fits, on the test block."""
    return [{"dataset_id": "dtp/walker2d/medium-replay-v1", "seed": 0, "block": "test", "fit": fit,
             "algorithm": "rwdtp", "gamma": 1.0, "p": 4.0, "n_estimators": k, "max_depth": d}
            for k in n_estimators for d in max_depths for fit in seeds]


# Racecar: chosen on the training track; every test cell is driven on each of the four tracks.
RACECAR_DATA = "dtp/racecar/train-track-v0"


def _racecar_base(dataset_id, algorithm):
    return dict(S.RACECAR.rcdtp if algorithm == "rcdtp" else S.RACECAR.rwdtp)


def _racecar_dt(fits):
    return [{"dataset_id": RACECAR_DATA, "seed": 0, "block": "test", "fit": fit, "algorithm": "dt"} for fit in fits]


racecar_validation_cells, _racecar_test_on_training_track = _protocol_grids(
    "racecar", lambda: [RACECAR_DATA], _racecar_base, ({"p": 1.0}, {"p": 4.0}), extra_test=_racecar_dt)


def racecar_cells(seeds=(0, 1, 2)):
    """The chosen RWDTP and RCDTP, DTP-BC and the Decision Transformer, each fitted on the data of every fit in
    ``seeds`` (0: as stored, k: bootstrap resample k) and tested on every track's test block."""
    from ..envs.tracks import TRACK_NAMES

    return [{**cell, "track": track} for cell in _racecar_test_on_training_track(seeds) for track in TRACK_NAMES]


# Maze2d at D4RL's sizes: RWDTP's horizon (gamma) and p; RCDTP's start target includes rules above the best
# episode's return (the paper's RCDTP beats its data), up to 5x the best. The course's sets are v2 (the stream cut
# at the planner's arrivals, as D4RL's script cuts it; maze2d-validation, maze2d-test, with %BC and DT). v1 (the
# same stream in evaluation-length segments) keeps its own pair, maze2d-v1-validation and maze2d-v1-test, trees
# only: the comparison that shows what the cut does (data/cards/maze2d.md). p = 1 joined the candidates with v2.
MAZE2D_RWDTP_CANDIDATES = tuple({"gamma": g, "p": p} for g in (0.99, 0.9975) for p in (1.0, 4.0, 8.0))
MAZE2D_V1_RWDTP_CANDIDATES = tuple({"gamma": g, "p": p} for g in (0.99, 0.9975) for p in (4.0, 8.0))
MAZE2D_RCDTP_TARGETS = ("q100", "q100+100", "q100+200", "q100+400")
MAZE2D_VERSION = "v2"


def maze2d_ids(version=MAZE2D_VERSION):
    """The three maze2d sets of one version, umaze first."""
    return [f"dtp/maze2d/{maze}-{version}" for maze in MAZES]


def _maze2d_baselines(fits):
    """%BC on the top 10 % and on all episodes, and the Decision Transformer, each with the validated budget."""
    return [{"dataset_id": dataset_id, "seed": 0, "block": "test", "fit": fit, "algorithm": algorithm, **extra}
            for dataset_id in maze2d_ids() for fit in fits
            for algorithm, extra in (("bc", {"top": 0.1}), ("bc", {"top": 1.0}), ("dt", {}))]


maze2d_validation_cells, maze2d_test_cells = _protocol_grids(
    "maze2d", maze2d_ids, lambda dataset_id, algorithm: {},
    MAZE2D_RWDTP_CANDIDATES, MAZE2D_RCDTP_TARGETS, extra_test=_maze2d_baselines)
maze2d_v1_validation_cells, maze2d_v1_test_cells = _protocol_grids(
    "maze2d-v1", lambda: maze2d_ids("v1"), lambda dataset_id, algorithm: {},
    MAZE2D_V1_RWDTP_CANDIDATES, MAZE2D_RCDTP_TARGETS)


# Kitchen: RWDTP's p (gamma = 1: the return counts the tasks still to do), the paper's K and D. The mixed sets are
# v1, on D4RL's kitchen-mixed target set (microwave, kettle, bottom burner, light switch; see kitchen_mixed_cells),
# with 100 and 400 demonstrations (mixed-400-v1 extends mixed-v1); complete-v1 is complete-v0 with a tail after
# the last target (see dtp_course.demonstrators.kitchen.KEEP_TAIL).
KITCHEN_PROTOCOL_IDS = ("dtp/kitchen/complete-v0", "dtp/kitchen/complete-v1", "dtp/kitchen/partial-v0",
                        "dtp/kitchen/mixed-v1", "dtp/kitchen/mixed-400-v1")
# The course's kitchen sets, one per D4RL definition (complete, partial, mixed): the rows lessons report. They
# were fixed before their test rows existed; complete-v0 and mixed-v1 stay in the grid as the comparison.
KITCHEN_COURSE_IDS = {"complete": "dtp/kitchen/complete-v1", "partial": "dtp/kitchen/partial-v0",
                      "mixed": "dtp/kitchen/mixed-400-v1"}
kitchen_validation_cells, kitchen_test_cells = _protocol_grids(
    "kitchen", lambda: list(KITCHEN_PROTOCOL_IDS),
    lambda dataset_id, algorithm: {} if algorithm == "rcdtp" else {"gamma": 1.0},
    ({"p": 1.0}, {"p": 4.0}))


# Why the trees fail on kitchen mixed: the same two tree policies on three definitions of the mixed data, on the
# validation block (nothing here touches the test block): v0 (the complete set's targets, random subtask order),
# v1 (D4RL's mixed target set, the kitchen's fixed order) and mixed-shuffled-v1 (D4RL's targets, random order);
# on v1 also D4RL's 280-step evaluation episodes beside our 400.
KITCHEN_MIXED_IDS = ("dtp/kitchen/mixed-v0", "dtp/kitchen/mixed-v1", "dtp/kitchen/mixed-shuffled-v1")


def kitchen_mixed_cells(seeds=None):
    """RWDTP (gamma 1, p 1) and RCDTP (start target: the best episode's return) on the three mixed sets, on the
    validation block (seeds unused); on ``mixed-v1`` also with 280-step episodes (D4RL's)."""
    cells = []
    for dataset_id in KITCHEN_MIXED_IDS:
        for steps in ((None, 280) if dataset_id.endswith("mixed-v1") else (None,)):
            cell = {"dataset_id": dataset_id, "seed": 0, "block": "validation", "fit": 0,
                    **({"episode_steps": steps} if steps else {})}
            cells += [{**cell, "algorithm": "rwdtp", "gamma": 1.0, "p": 1.0},
                      {**cell, "algorithm": "rcdtp", "target": "q100"}]
    return cells


# Return conditioning (lesson 12): RCDTP asked for a sweep of start targets on the v1 medium-replay sets, and the
# Decision Transformer (its validated budget: plateau on the validation block or 20 minutes) on hopper's, each
# fitted on 3 data (fit 0: as stored; k: bootstrap resample k) and driven on the test block at every target.
RETURN_SWEEP = ("x0.1", "x0.25", "x0.5", "x0.75", "x1", "x1.25")   # times the best episode return in the data
DT_SWEEP = ("x0.25", "x0.5", "x1", "x1.25")


def return_conditioning_cells(seeds=(0, 1, 2)):
    """RCDTP on hopper and walker2d medium-replay-v1 at each target of ``RETURN_SWEEP``, and the Decision
    Transformer on hopper's at each of ``DT_SWEEP``; ``seeds`` are the fits, every cell on the test block."""
    cells = []
    for robot in ("hopper", "walker2d"):
        cell = {"dataset_id": f"dtp/{robot}/medium-replay-v1", "seed": 0, "block": "test"}
        cells += [{**cell, "fit": fit, "algorithm": "rcdtp", "target": target}
                  for fit in seeds for target in RETURN_SWEEP]
    cells += [{"dataset_id": "dtp/hopper/medium-replay-v1", "seed": 0, "block": "test", "fit": fit,
               "algorithm": "dt", "target": target} for fit in seeds for target in DT_SWEEP]
    return cells


# Adroit: RWDTP's K = 50 and p in {0, 1, 4}; RCDTP's K = 300 (S.ADROIT). The pen's set is v1, from its SAC actor
# (pen-v0's scripted controller only holds the pen; data/cards/adroit.md).
ADROIT_PROTOCOL_IDS = ("dtp/door/expert-v0", "dtp/hammer/expert-v0", "dtp/relocate/expert-v0", "dtp/pen/expert-v1")


def _adroit_base(dataset_id, algorithm):
    return dict(S.ADROIT.rcdtp) if algorithm == "rcdtp" else {"gamma": 1.0, "n_estimators": S.ADROIT.rwdtp["n_estimators"]}


adroit_validation_cells, adroit_test_cells = _protocol_grids(
    "adroit", lambda: list(ADROIT_PROTOCOL_IDS), _adroit_base,
    ({"p": 0.0}, {"p": 1.0}, {"p": 4.0}))


GRIDS = {
    "table1": (table1_cells, "table1.csv"),
    "delayed": (delayed_cells, "delayed_rewards.csv"),
    "p-sweep": (p_sweep_cells, "p_sweep.csv"),
    "trees": (trees_sweep_cells, "trees_sweep.csv"),
    "iql": (iql_cells, "iql_guided.csv"),
    "maze2d": (maze2d_cells, "maze2d.csv"),
    "adroit": (adroit_cells, "adroit.csv"),
    "kitchen": (kitchen_cells, "kitchen.csv"),
    "table1-validation": (table1_validation_cells, "table1_validation.csv"),
    "table1-size-validation": (table1_size_validation_cells, "table1_size_validation.csv"),
    "table1-test": (table1_test_cells, "table1_test.csv"),
    "iql-test": (iql_test_cells, "iql_test.csv"),
    "iql-noise-test": (iql_noise_test_cells, "iql_noise_test.csv"),
    "delayed-test": (delayed_test_cells, "delayed_test.csv"),
    "p-sweep-test": (p_sweep_test_cells, "p_sweep_test.csv"),
    "trees-test": (trees_test_cells, "trees_test.csv"),
    "racecar-validation": (racecar_validation_cells, "racecar_validation.csv"),
    "racecar-test": (racecar_cells, "racecar_test.csv"),
    "maze2d-validation": (maze2d_validation_cells, "maze2d_validation.csv"),
    "maze2d-test": (maze2d_test_cells, "maze2d_test.csv"),
    "maze2d-v1-validation": (maze2d_v1_validation_cells, "maze2d_v1_validation.csv"),
    "maze2d-v1-test": (maze2d_v1_test_cells, "maze2d_v1_test.csv"),
    "kitchen-validation": (kitchen_validation_cells, "kitchen_validation.csv"),
    "kitchen-test": (kitchen_test_cells, "kitchen_test.csv"),
    "kitchen-mixed": (kitchen_mixed_cells, "kitchen_mixed.csv"),
    "return-conditioning": (return_conditioning_cells, "return_conditioning.csv"),
    "adroit-validation": (adroit_validation_cells, "adroit_validation.csv"),
    "adroit-test": (adroit_test_cells, "adroit_test.csv"),
}
GRID_NAMES = tuple(GRIDS)
