"""The reliability issue, item by item: each test names the item it covers.

A hostile but realistic user on a fresh clone, in quick mode. First the items
that lose data or give a silently wrong answer (1, 4, 5), then crashes and
tracebacks: ids without a version, concurrent makers, read-only stores,
signals, user errors that printed tracebacks, wrong argument types, evaluate of
another env's dataset, reproduce with nothing left, a slow ``--help``. Then the
parts already fixed on main, each checked once (atomic writes, locks, stale
staging folders, hashes, file checks).

CLI tests call :func:`dtp_course.cli.main` and read ``capsys``; signals and
concurrency need real processes and run the CLI in subprocesses.
"""

import base64
import dataclasses
import hashlib
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from gymnasium import spaces

from dtp_course import OfflineDataset, RCDTP, RWDTP, evaluate, load_dataset, load_policy
from dtp_course import cli
from dtp_course.cli import main
from dtp_course.config import REPO_ROOT
from dtp_course.demonstrators import sac_robots
from dtp_course.demonstrators.sac import SACConfig
from dtp_course.errors import CorruptFileError, DatasetUnavailableError, DTPError, EnvironmentMismatchError, \
    InvalidInputError
from dtp_course.minari_io import STAGING_PREFIX
from dtp_course.store import is_on_disk, make_dataset

CARTPOLE = "dtp/cartpole/medium-v0"
PENDULUM = "dtp/pendulum/medium-v0"


# ----------------------------------------------------------------------------- helpers and fixtures

def error_line(capsys):
    """The one line a refused command printed on stderr (fails unless it is exactly one ``dtp-course: error:``)."""
    err = capsys.readouterr().err
    lines = err.splitlines()
    assert len(lines) == 1, f"expected one line on stderr, got:\n{err}"
    assert lines[0].startswith("dtp-course: error: "), lines[0]
    return lines[0]


def refused(capsys, argv):
    """Run ``argv``; assert exit status 2 and one error line; return that line."""
    assert main(argv) == 2
    return error_line(capsys)


def staging_folders(root):
    return sorted(Path(root).glob(f"{STAGING_PREFIX}*")) if Path(root).exists() else []


def snapshot(folder):
    """Every file under ``folder`` with its bytes' hash and modification time (to prove nothing changed)."""
    folder = Path(folder)
    if not folder.exists():
        return None
    return {str(p.relative_to(folder)): (hashlib.sha256(p.read_bytes()).hexdigest(), p.stat().st_mtime_ns)
            for p in sorted(folder.rglob("*")) if p.is_file()}


def cli_env(minari_path):
    """Environment for a CLI subprocess: quick mode, a private store, this worktree first on the path."""
    env = dict(os.environ, DTP_QUICK="1", MINARI_DATASETS_PATH=str(minari_path), MUJOCO_GL="egl",
               PYTHONPATH=os.pathsep.join([str(REPO_ROOT), os.environ.get("PYTHONPATH", "")]))
    return env


# A child of a background job may inherit SIGINT ignored, and the CLI keeps an ignored signal ignored; the
# tests want a user's terminal, where Ctrl-C works. (No preexec_fn: it is unsafe once JAX threads run here.)
_CLI_WITH_DEFAULT_SIGNALS = """
import runpy, signal, sys
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)
if signal.getsignal(signal.SIGTERM) is signal.SIG_IGN:
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
sys.argv[0] = "dtp-course"
runpy.run_module("dtp_course.cli", run_name="__main__", alter_sys=True)
"""


def start_cli(args, minari_path):
    return subprocess.Popen([sys.executable, "-c", _CLI_WITH_DEFAULT_SIGNALS, *args], env=cli_env(minari_path),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def wait_for(predicate, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.05)
    pytest.fail(f"timed out waiting for {what}")


@pytest.fixture(scope="module")
def cartpole(tmp_path_factory):
    """A private store holding the quick CartPole dataset, and a tiny RWDTP fitted on it, saved to a file."""
    root = tmp_path_factory.mktemp("cartpole") / "minari"
    patch = pytest.MonkeyPatch()
    patch.setenv("MINARI_DATASETS_PATH", str(root))
    try:
        dataset = load_dataset(CARTPOLE, progress=False)
    finally:
        patch.undo()
    policy = RWDTP(n_estimators=5, max_depth=3, verbose=False).fit(dataset)
    path = root.parent / "cartpole.policy.json"
    policy.save(path)
    rcdtp = RCDTP(n_estimators=5, max_depth=3, verbose=False).fit(dataset)
    rcdtp_path = rcdtp.save(root.parent / "cartpole-rcdtp.policy.json")
    return SimpleNamespace(root=root, store=root.with_name("minari-quick"), dataset=dataset, policy=policy,
                           path=path, rcdtp=rcdtp, rcdtp_path=rcdtp_path)


@pytest.fixture
def in_cartpole_store(cartpole, monkeypatch):
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(cartpole.root))
    return cartpole


@pytest.fixture
def checkpoints(tmp_path, monkeypatch):
    """SAC checkpoints in a private folder (never the real data/checkpoints, where runs may be training)."""
    folder = tmp_path / "checkpoints"
    monkeypatch.setattr(sac_robots, "CHECKPOINTS", folder)
    return folder


def fake_checkpoint(folder, **meta_changes):
    """A checkpoint file holding only its settings (what train reads before it starts)."""
    meta = {"version": 1, "env_id": "Hopper-v5", "config": dataclasses.asdict(SACConfig(hidden=256,
                                                                                         total_steps=1_000_000)),
            "seed": 0, "batch_rng": {}, "counters": {"step": 100, "episodes": 3}}
    meta.update(meta_changes)
    folder.mkdir(parents=True, exist_ok=True)
    np.savez(folder / "checkpoint.npz", meta=np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8))
    (folder / "curve.csv").write_text("step,eval_return_mean\n")
    return folder / "checkpoint.npz"


ARS_FILES = REPO_ROOT / "data" / "demonstrators"


# ----------------------------------------------------------------------------- item 1: demonstrators train

def test_item1_demonstrators_train_negative_steps_writes_nothing(checkpoints, capsys):
    before = snapshot(ARS_FILES)
    line = refused(capsys, ["demonstrators", "train", "hopper", "--steps", "-5"])
    assert "--steps" in line and "positive" in line
    with pytest.raises(InvalidInputError, match="positive integer"):
        sac_robots.train("hopper", total_steps=-5)
    with pytest.raises(InvalidInputError, match="positive integer"):
        sac_robots.train("hopper", total_steps=0)
    assert not checkpoints.exists()
    assert snapshot(ARS_FILES) == before  # the committed demonstrator runs are untouched


def test_item1_demonstrators_train_negative_seed_writes_nothing(checkpoints, capsys):
    refused(capsys, ["demonstrators", "train", "walker2d", "--seed", "-5"])
    with pytest.raises(InvalidInputError, match="seed"):
        sac_robots.train("walker2d", seed=-5)
    with pytest.raises(InvalidInputError, match="seed"):
        sac_robots.train("walker2d", seed="a")
    assert not checkpoints.exists()


def test_item1_demonstrators_train_refuses_fresh_run_over_a_checkpoint(checkpoints, capsys):
    fake_checkpoint(sac_robots.checkpoint_dir("hopper"))
    before = snapshot(checkpoints)
    assert "--resume" in refused(capsys, ["demonstrators", "train", "hopper"])
    assert snapshot(checkpoints) == before


def test_item1_demonstrators_train_resume_without_checkpoint_writes_nothing(checkpoints, capsys):
    assert "no checkpoint" in refused(capsys, ["demonstrators", "train", "halfcheetah", "--resume"])
    assert not checkpoints.exists()


@pytest.mark.parametrize("damage, expected", [
    ("corrupt", "unreadable"),
    ("another env", "HalfCheetah-v5 run"),
    ("other settings", "other settings"),
    ("other seed", "seed 3"),
    ("other version", "version"),
    ("beyond --steps", "beyond --steps"),
])
def test_item1_demonstrators_train_resume_refuses_a_checkpoint_it_cannot_continue(checkpoints, capsys, damage,
                                                                                    expected):
    folder = sac_robots.checkpoint_dir("hopper")
    changes = {"another env": {"env_id": "HalfCheetah-v5"},
               "other settings": {"config": dataclasses.asdict(SACConfig(hidden=64, total_steps=1_000_000))},
               "other seed": {"seed": 3}, "other version": {"version": 99},
               "beyond --steps": {"counters": {"step": 5000, "episodes": 9}}}.get(damage, {})
    path = fake_checkpoint(folder, **changes)
    if damage == "corrupt":
        path.write_bytes(np.random.default_rng(0).bytes(3000))
    before = snapshot(checkpoints)
    argv = ["demonstrators", "train", "hopper", "--resume"] + (["--steps", "1000"] if damage == "beyond --steps"
                                                               else [])
    assert expected in refused(capsys, argv)
    assert snapshot(checkpoints) == before


def test_item1_demonstrators_train_refuses_a_folder_another_process_trains(checkpoints, capsys):
    path = fake_checkpoint(sac_robots.checkpoint_dir("walker2d"), env_id="Walker2d-v5")
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        (path.parent / "pid").write_text(f"{sleeper.pid}\n")
        before = snapshot(checkpoints)
        assert f"process {sleeper.pid}" in refused(capsys, ["demonstrators", "train", "walker2d", "--resume"])
        assert snapshot(checkpoints) == before
    finally:
        sleeper.kill()
        sleeper.wait()


def test_item1_demonstrators_train_runs_then_resumes(checkpoints, capsys):
    """The command's wiring end to end, on a budget inside SAC's random-action warm-up (no gradient steps)."""
    assert main(["demonstrators", "train", "hopper", "--steps", "40"]) == 0
    assert '"step": 40' in capsys.readouterr().out
    checkpoint = sac_robots.checkpoint_dir("hopper") / "checkpoint.npz"
    before = snapshot(checkpoints)
    assert "--resume" in refused(capsys, ["demonstrators", "train", "hopper", "--steps", "80"])
    assert snapshot(checkpoints) == before
    assert main(["demonstrators", "train", "hopper", "--steps", "80", "--resume"]) == 0
    assert sac_robots.status("hopper")["step"] == 80
    assert sac_robots.checkpoint_meta(checkpoint)["seed"] == 0


def test_item1_sac_robots_keep_the_settings_of_the_running_trainings():
    for name, (env_id, target) in {"hopper": ("Hopper-v5", 3200), "halfcheetah": ("HalfCheetah-v5", 7000),
                                   "walker2d": ("Walker2d-v5", 3500)}.items():
        robot = sac_robots.ROBOTS[name]
        assert (robot.env_id, robot.target, robot.seed) == (env_id, target, 0)
        assert robot.config == SACConfig(hidden=256, total_steps=1_000_000)
    assert sac_robots.CHECKPOINTS == REPO_ROOT / "data" / "checkpoints"


def test_item1_demonstrators_show_still_prints_the_ars_runs(checkpoints, capsys):
    for robot in cli.ROBOT_NAMES:
        assert main(["demonstrators", "show", robot]) == 0
        assert json.loads(capsys.readouterr().out)["method"].startswith("ARS")


def test_item1_robot_and_grid_choices_match_the_modules():
    from dtp_course.demonstrators import locomotion
    from dtp_course.experiments import GRIDS

    assert cli.ROBOT_NAMES == tuple(sorted(sac_robots.ROBOTS)) == tuple(sorted(locomotion.ROBOTS))
    assert cli.GRID_NAMES == tuple(sorted(GRIDS))


# ----------------------------------------------------------------------------- item 4: zero trees

def test_item4_train_zero_trees_is_refused(store, tmp_path, capsys):
    out = tmp_path / "p.json"
    for option in ("--n-estimators", "--max-depth"):
        assert option in refused(capsys, ["train", "rwdtp", CARTPOLE, "--out", str(out), option, "0"])
    for algorithm in ("rwdtp", "rcdtp"):
        with pytest.raises(InvalidInputError, match="n_estimators"):
            cli.build_policy(algorithm, n_estimators=0)
        with pytest.raises(InvalidInputError, match="max_depth"):
            cli.build_policy(algorithm, max_depth=0)
    assert not out.exists() and not is_on_disk(CARTPOLE)  # refused before the dataset was made


def test_item4_train_defaults_apply_only_when_not_given():
    assert cli.build_policy("rwdtp").get_params()["n_estimators"] == 100
    assert cli.build_policy("rwdtp").get_params()["max_depth"] == 11
    assert cli.build_policy("rcdtp").get_params()["n_estimators"] == 1000
    assert cli.build_policy("rcdtp").get_params()["max_depth"] == 6
    assert cli.build_policy("rwdtp", n_estimators=3, max_depth=2).get_params()["n_estimators"] == 3


# ----------------------------------------------------------------------------- item 5: non-finite targets

@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_item5_rcdtp_refuses_non_finite_targets_and_rewards(in_cartpole_store, bad):
    policy = in_cartpole_store.rcdtp
    with pytest.raises(InvalidInputError, match="finite"):
        policy.reset(bad)
    with pytest.raises(InvalidInputError, match="finite"):
        policy.reset(np.array([1.0, bad]))
    policy.reset(100.0)
    with pytest.raises(InvalidInputError, match="finite"):
        policy.observe(bad)
    with pytest.raises(InvalidInputError, match="finite"):
        policy.predict(np.zeros((1, 4)), returns_to_go=bad, timesteps=0)
    with pytest.raises(InvalidInputError, match="finite"):
        evaluate(policy, in_cartpole_store.dataset, episodes=1, target_return=bad, progress=False)


def test_item5_cli_evaluate_refuses_non_finite_target(in_cartpole_store, capsys):
    assert "finite" in refused(capsys, ["evaluate", str(in_cartpole_store.rcdtp_path), "--target-return", "nan"])


# ----------------------------------------------------------------------------- crashes and tracebacks

def test_ids_without_a_version_are_refused(store, capsys):
    for call in (load_dataset, make_dataset):
        with pytest.raises(InvalidInputError, match="version"):
            call("dtp/cartpole/medium")
        with pytest.raises(InvalidInputError):
            call(None)
    assert "version at the end" in refused(capsys, ["datasets", "make", "dtp/cartpole/medium"])


def test_concurrent_makes_of_one_id_both_succeed(tmp_path):
    root = tmp_path / "minari"
    makers = [start_cli(["datasets", "make", CARTPOLE], root) for _ in range(2)]
    results = [maker.communicate(timeout=600) for maker in makers]
    for maker, (out, err) in zip(makers, results):
        assert maker.returncode == 0, err
        assert "Traceback" not in err
        assert "written to" in out
    store = root.with_name("minari-quick")
    assert staging_folders(store) == []
    env = cli_env(root)
    check = subprocess.run([sys.executable, "-c", f"from dtp_course import load_dataset; "
                            f"print(len(load_dataset({CARTPOLE!r}, progress=False)))"],
                           env=env, capture_output=True, text=True, timeout=300)
    assert check.returncode == 0 and int(check.stdout) > 0, check.stderr


def _read_only(folder):
    """Make ``folder`` read-only even for root (chattr +i); returns an undo function, or None if impossible."""
    folder.mkdir(parents=True, exist_ok=True)
    if os.geteuid() != 0:
        folder.chmod(0o555)
        return lambda: folder.chmod(0o755)
    if shutil.which("chattr") and subprocess.run(["chattr", "+i", str(folder)], capture_output=True).returncode == 0:
        return lambda: subprocess.run(["chattr", "-i", str(folder)], check=True)
    return None


def test_make_into_read_only_store_fails_before_generating(store, monkeypatch, capsys):
    from dtp_course import store as store_module

    def generate(*args, **kwargs):
        raise AssertionError("generation started in a read-only store")

    monkeypatch.setattr(store_module, "_generate", generate)
    undo = _read_only(store)
    if undo is None:
        pytest.skip("cannot make a folder read-only here")
    try:
        with pytest.raises(DatasetUnavailableError, match="MINARI_DATASETS_PATH"):
            make_dataset(CARTPOLE)
        assert "cannot write datasets" in refused(capsys, ["datasets", "make", CARTPOLE])
    finally:
        undo()
    assert list(store.iterdir()) == []


def _interrupt_make(tmp_path, signum):
    root = tmp_path / "minari"
    store = root.with_name("minari-quick")
    maker = start_cli(["datasets", "make", PENDULUM], root)
    try:
        wait_for(lambda: staging_folders(store) or maker.poll() is not None, 300, "the staging folder")
        assert maker.poll() is None, maker.communicate()
        time.sleep(1.0)  # well inside the generation
        maker.send_signal(signum)
        out, err = maker.communicate(timeout=120)
    finally:
        if maker.poll() is None:
            maker.kill()
            maker.wait()
    return maker.returncode, err, store


def test_sigterm_during_make_leaves_no_staging_folder(tmp_path):
    code, err, store = _interrupt_make(tmp_path, signal.SIGTERM)
    assert code == 143
    assert err.splitlines() == ["dtp-course: terminated"]
    assert staging_folders(store) == []
    assert not (store / PENDULUM).exists()


def test_sigint_exits_130_with_one_line(tmp_path):
    code, err, store = _interrupt_make(tmp_path, signal.SIGINT)
    assert code == 130
    assert err.splitlines() == ["dtp-course: interrupted"]
    assert staging_folders(store) == []


def test_interrupt_and_terminate_in_process_print_one_line_and_restore_handlers(monkeypatch, capsys):
    before = signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)

    def raising(exception):
        def run(args):
            raise exception()
        return run

    for exception, code, line in ((KeyboardInterrupt, 130, "dtp-course: interrupted"),
                                  (cli.Terminated, 143, "dtp-course: terminated")):
        monkeypatch.setattr(cli, "_datasets_list", raising(exception))
        assert main(["datasets", "list"]) == code
        assert capsys.readouterr().err.splitlines() == [line]
    assert (signal.getsignal(signal.SIGTERM), signal.getsignal(signal.SIGINT)) == before


def test_user_errors_from_oserror_are_one_line(monkeypatch, capsys):
    def run(args):
        raise PermissionError(13, "Permission denied", "/somewhere/file")

    monkeypatch.setattr(cli, "_datasets_list", run)
    assert refused(capsys, ["datasets", "list"]) == "dtp-course: error: Permission denied: /somewhere/file"


def test_argparse_errors_are_one_line_and_help_exits_0(capsys):
    for argv in ([], ["bogus"], ["train"], ["train", "rwdtp", CARTPOLE], ["evaluate", "x", "--episodes", "two"],
                 ["train", "rwdtp", CARTPOLE, "--out", "x", "--p", "nan"], ["reproduce", "table9"],
                 ["evaluate", "x", "--seed", "-5"], ["demonstrators", "train", "ant"]):
        assert "--help" in refused(capsys, argv)
    assert main(["--help"]) == 0
    assert "usage: dtp-course" in capsys.readouterr().out
    assert main(["train", "--help"]) == 0
    assert "--n-estimators" in capsys.readouterr().out


def test_user_error_missing_policy_file(store, tmp_path, capsys):
    assert "no policy file" in refused(capsys, ["evaluate", str(tmp_path / "missing.json")])


def test_user_error_p_nan_and_negative_seed_refused_before_the_data(store, tmp_path, capsys):
    out = str(tmp_path / "p.json")
    for extra in (["--p", "nan"], ["--p", "-1"], ["--gamma", "0"], ["--seed", "-5"], ["--gamma", "inf"]):
        refused(capsys, ["train", "rwdtp", CARTPOLE, "--out", out, *extra])
    assert "RWDTP's" in refused(capsys, ["train", "rcdtp", CARTPOLE, "--out", out, "--p", "2"])
    assert not is_on_disk(CARTPOLE)


def test_user_error_out_folder_missing_is_checked_before_the_fit(store, tmp_path, monkeypatch, capsys):
    from dtp_course import policies

    monkeypatch.setattr(policies.RWDTP, "fit", lambda *a: pytest.fail("fitted before checking --out"))
    line = refused(capsys, ["train", "rwdtp", CARTPOLE, "--out", str(tmp_path / "no" / "such" / "p.json")])
    assert "does not exist" in line
    assert "is a folder" in refused(capsys, ["train", "rwdtp", CARTPOLE, "--out", str(tmp_path)])
    assert not is_on_disk(CARTPOLE)  # not even the dataset was made


def test_user_error_out_folder_not_writable(store, tmp_path, capsys):
    folder = tmp_path / "locked"
    undo = _read_only(folder)
    if undo is None:
        pytest.skip("cannot make a folder read-only here")
    try:
        assert "cannot write" in refused(capsys, ["train", "rwdtp", CARTPOLE, "--out", str(folder / "p.json")])
    finally:
        undo()
    assert not is_on_disk(CARTPOLE)


def _damaged_copy(source, target, edit):
    document = json.loads(Path(source).read_text())
    edit(document)
    Path(target).write_text(json.dumps(document))
    return target


@pytest.mark.parametrize("space", [
    {"type": "Box", "low": [1.0], "high": [0.0], "dtype": "float32"},
    {"type": "Box", "low": "abc", "high": [1.0], "dtype": "float32"},
    {"type": "Box", "low": [0.0], "high": [1.0], "dtype": "nonsense"},
    {"type": "Discrete", "n": 0, "start": 0},
    {"type": "Discrete", "n": 10 ** 30, "start": 0},
    {"type": "Discrete", "n": 2, "start": 5},  # its labels 0 and 1 lie outside
    {"type": "Box", "low": [-1.0], "high": [1.0], "dtype": "float32"},  # the trees are a classifier
    {"type": "MultiBinary"},
    None,
    [1, 2],
])
def test_user_error_bad_action_space_in_a_file(in_cartpole_store, tmp_path, capsys, space):
    path = _damaged_copy(in_cartpole_store.path, tmp_path / "bad.json",
                         lambda d: d["fitted"].__setitem__("action_space", space))
    with pytest.raises(CorruptFileError):
        load_policy(path)
    assert "re-train" in refused(capsys, ["evaluate", str(path)])


def test_user_error_evaluate_arguments(in_cartpole_store, capsys):
    path = str(in_cartpole_store.path)
    for extra in (["--episodes", "0"], ["--seed", "-5"], ["--target-return", "inf"]):
        refused(capsys, ["evaluate", path, *extra])
    assert "RCDTP" in refused(capsys, ["evaluate", path, "--target-return", "10"])  # an RWDTP has no target


@pytest.mark.parametrize("make_call", [
    lambda d: RWDTP(p="x", n_estimators=2, max_depth=2, verbose=False).fit(d),
    lambda d: RWDTP(seed="a", n_estimators=2, max_depth=2, verbose=False).fit(d),
    lambda d: RCDTP(seed=-1, n_estimators=2, max_depth=2, verbose=False).fit(d),
    lambda d: RWDTP(n_estimators=2, max_depth=2, verbose="yes").fit(d),
    lambda d: RWDTP(n_estimators=2, max_depth=2, verbose=False, max_bin=-1).fit(d),
    lambda d: RWDTP(n_estimators=2, max_depth=2, verbose=False, subsample="x").fit(d),
    lambda d: RWDTP(n_estimators=2, max_depth=2, verbose=False).fit("not a dataset"),
])
def test_wrong_argument_types_for_fit_raise_dtp_errors(line_dataset, make_call):
    with pytest.raises(InvalidInputError):
        make_call(line_dataset)


def test_wrong_argument_types_at_run_time_raise_dtp_errors(in_cartpole_store):
    rcdtp, rwdtp, dataset = in_cartpole_store.rcdtp, in_cartpole_store.policy, in_cartpole_store.dataset
    for call in (lambda: rcdtp.reset("abc"), lambda: rcdtp.reset([[1.0, 2.0]]), lambda: rcdtp.reset([]),
                 lambda: rwdtp.act(["a", "b", "c", "d"]), lambda: rwdtp.act("abcd"), lambda: rwdtp.act(None),
                 lambda: rwdtp.act({"x": 1}), lambda: rwdtp.predict(np.zeros((2, 3)))):
        with pytest.raises(InvalidInputError):
            call()
    rcdtp.reset(np.array([10.0, 20.0]))
    with pytest.raises(InvalidInputError, match="shape"):
        rcdtp.observe(np.ones(3))  # was broadcast into three targets, or a numpy error
    with pytest.raises(InvalidInputError, match=">= 0"):
        rcdtp.predict(np.zeros((1, 4)), 1.0, -1)
    for kwargs in ({"episodes": True}, {"episodes": 1.5}, {"episodes": "2"}, {"seed": "a"}, {"seed": True},
                   {"seed": -1}, {"target_return": "1"}, {"target_return": True}, {"target_return": 10 ** 400},
                   {"progress": "no"}):
        with pytest.raises(InvalidInputError):
            evaluate(rwdtp, dataset, **{"episodes": 1, "progress": False, **kwargs})
    with pytest.raises(InvalidInputError):
        evaluate("not a policy", dataset, episodes=1, progress=False)
    with pytest.raises(InvalidInputError, match="cannot make env"):
        evaluate(rwdtp, "NoSuchEnv-v0", episodes=1, progress=False)
    with pytest.raises(EnvironmentMismatchError):
        evaluate(rwdtp, "Pendulum-v1", episodes=1, progress=False)


def test_evaluate_dataset_of_another_env_is_refused_before_making_it(in_cartpole_store, capsys):
    line = refused(capsys, ["evaluate", str(in_cartpole_store.path), "--dataset", PENDULUM])
    assert "Pendulum-v1" in line and "CartPole-v1" in line
    assert not is_on_disk(PENDULUM)


def test_reproduce_with_nothing_left_to_do_exits_0_with_the_summary(in_cartpole_store, tmp_path, monkeypatch,
                                                                    capsys):
    from dtp_course import experiments
    from dtp_course.dataset import content_hash
    from dtp_course.experiments.grid import row_key, write_rows

    cell = {"dataset_id": CARTPOLE, "algorithm": "rwdtp", "seed": 0}
    monkeypatch.setitem(experiments.GRIDS, "table1", (lambda seeds: [dict(cell, seed=s) for s in seeds], "t.csv"))
    out = tmp_path / "grid.csv"
    write_rows(out, [{"key": row_key(cell), **cell, "rewards": "", "settings": "{}", "fit_seconds": 1.0,
                      "return_mean": 500.0, "return_std": 0.0, "score": 100.0, "episodes": 1,
                      "data_sha256": content_hash(in_cartpole_store.dataset)}])
    before = out.read_bytes()
    assert main(["reproduce", "table1", "--seeds", "0", "--out", str(out)]) == 0
    captured = capsys.readouterr()
    assert "nothing left to do" in captured.out and "100.0" in captured.out
    assert captured.err == ""
    assert out.read_bytes() == before
    assert "no cells left" in refused(capsys, ["reproduce", "table1", "--seeds", "0", "--out", str(out),
                                               "--algorithm", "nothing"])


def test_help_is_fast_and_imports_nothing_heavy(tmp_path):
    heavy = {"xgboost", "torch", "d3rlpy", "minari", "mujoco", "pybullet", "jax", "sklearn"}
    for argv in (["--help"], ["train", "--help"], ["demonstrators", "train", "--help"], ["reproduce", "--help"]):
        result = subprocess.run([sys.executable, "-X", "importtime", "-m", "dtp_course.cli", *argv],
                                env=cli_env(tmp_path / "minari"), capture_output=True, text=True, timeout=120)
        assert result.returncode == 0, result.stderr
        modules = {line.split("|")[-1].strip() for line in result.stderr.splitlines()
                   if line.startswith("import time:")}
        imported = {module.split(".")[0] for module in modules}
        assert not heavy & imported, f"{argv} imported {heavy & imported}"
        # Of the package, only what parsing needs (the package itself registers its env ids with gymnasium, from
        # the light tables of dtp_course.envs and its submodules: string entry points, no simulator).
        ours = {module for module in modules if module.startswith("dtp_course") and
                not module.startswith("dtp_course.envs.")}
        assert ours <= {"dtp_course", "dtp_course.envs", "dtp_course.errors", "dtp_course.cli"}, ours
        assert "tqdm" not in imported and "pandas" not in imported
    # CPU time, not wall time: the machine running the tests may be busy with other jobs.
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([sys.executable, "-m", "dtp_course.cli", "--help"], env=cli_env(tmp_path / "minari"),
                   capture_output=True, check=True, timeout=120)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    assert cpu < 1.0, f"dtp-course --help took {cpu:.2f} s of CPU"


# ----------------------------------------------------------------------------- already fixed on main, checked once

def test_main_policy_save_is_atomic(line_dataset, tmp_path, monkeypatch):
    from dtp_course import atomic

    path = tmp_path / "p.json"
    RWDTP(n_estimators=2, max_depth=2, verbose=False).fit(line_dataset).save(path)
    before = path.read_bytes()

    def full_disk(*args, **kwargs):   # the new file is written in full, then the move fails
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(atomic.os, "replace", full_disk)
    with pytest.raises(OSError):
        RWDTP(n_estimators=3, max_depth=2, verbose=False).fit(line_dataset).save(path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.json"]  # no temporary file left


def test_main_overwrite_keeps_the_old_dataset_until_the_new_one_is_complete(store, monkeypatch):
    from dtp_course import minari_io

    make_dataset(CARTPOLE, progress=False)
    old = load_dataset(CARTPOLE, progress=False)

    def fail(*args, **kwargs):
        raise RuntimeError("disk died while reading back")

    original = minari_io.from_minari
    monkeypatch.setattr(minari_io, "from_minari", fail)
    with pytest.raises(RuntimeError):
        make_dataset(CARTPOLE, overwrite=True, progress=False)
    monkeypatch.setattr(minari_io, "from_minari", original)
    assert staging_folders(store) == []
    again = load_dataset(CARTPOLE, progress=False)
    np.testing.assert_array_equal(again.actions, old.actions)


def test_main_stale_staging_folders_of_dead_processes_are_removed(store):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    store.mkdir(parents=True)
    from dtp_course.minari_io import _host

    stale = store / f"{STAGING_PREFIX}{_host()}-{dead.pid}-abc"
    live = store / f"{STAGING_PREFIX}{_host()}-{os.getppid()}-xyz"  # a running process's folder stays
    other_host = store / f"{STAGING_PREFIX}otherhost-{dead.pid}-abc"  # another machine's: not ours to judge
    for folder in (stale, live, other_host):
        folder.mkdir()
    make_dataset(CARTPOLE, progress=False)
    assert not stale.exists() and live.exists() and other_host.exists()


def test_main_content_hash_is_checked_on_load(store):
    import h5py

    make_dataset(CARTPOLE, progress=False)
    with h5py.File(store / CARTPOLE / "data" / "main_data.hdf5", "r+") as f:
        f["episode_0"]["rewards"][0] += 1.0
    with pytest.raises(CorruptFileError, match="content hash"):
        load_dataset(CARTPOLE, progress=False)


def test_main_datasets_check_actions_and_are_read_only(line_dataset):
    with pytest.raises(InvalidInputError, match="outside the action space"):
        OfflineDataset.from_arrays(np.zeros((3, 1)), np.full((3, 1), 5.0), np.zeros(3), [True, False, False],
                                   spaces.Box(-1.0, 1.0, (1,), np.float32))
    with pytest.raises(ValueError, match="read-only"):
        line_dataset.rewards[0] = 1.0


def test_main_policy_file_version_and_model_checksum_are_checked(line_dataset, tmp_path):
    path = RWDTP(n_estimators=2, max_depth=2, verbose=False).fit(line_dataset).save(tmp_path / "p.json")
    with pytest.raises(CorruptFileError, match="version 99"):
        load_policy(_damaged_copy(path, tmp_path / "v.json", lambda d: d.__setitem__("format_version", 99)))

    def flip(document):
        raw = bytearray(base64.b64decode(document["model"]))
        raw[len(raw) // 2] ^= 0xFF
        document["model"] = base64.b64encode(bytes(raw)).decode()

    with pytest.raises(CorruptFileError, match="damaged"):
        load_policy(_damaged_copy(path, tmp_path / "m.json", flip))


def test_main_policy_hyperparameters_are_checked(line_dataset):
    for kwargs in ({"gamma": 0.0}, {"gamma": 1.5}, {"p": -1.0}, {"p": float("nan")}, {"n_estimators": 0},
                   {"max_depth": -1}, {"seed": 2 ** 70}, {"nonsense": 1}):
        with pytest.raises(InvalidInputError):
            RWDTP(verbose=False, **{"n_estimators": 2, "max_depth": 2, **kwargs}).fit(line_dataset)
