"""dtp_course.envs.register_envs: every env id of the course, registered once, with no heavy import.

The subprocess checks import ``dtp_course.envs`` on its own: its parent package
``dtp_course`` is set up bare (without running ``dtp_course/__init__.py``), so
they measure what ``dtp_course.envs`` itself imports and registers.
"""

import importlib.util
import json
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import gymnasium as gym

from dtp_course.envs import ENVS, register_envs
from dtp_course.envs.robotics import GYMNASIUM_ROBOTICS_ENVS, import_gymnasium_robotics

PACKAGE_DIR = Path(importlib.util.find_spec("dtp_course").submodule_search_locations[0])
HEAVY = ("pybullet", "mujoco", "gymnasium_robotics")
EXPECTED_IDS = {
    "dtp/Racecar-v0", "dtp/Hover-v0", "dtp/HoverGoal-v0",
    "dtp/Maze2d_UMaze-v0", "dtp/Maze2d_Medium-v0", "dtp/Maze2d_Large-v0",
    "dtp/FrankaKitchen-v0", "dtp/FrankaKitchenMixed-v0", "dtp/AdroitHandPen100-v1",
    "AdroitHandDoor-v1", "AdroitHandHammer-v1", "AdroitHandRelocate-v1", "AdroitHandPen-v1",
    "FrankaKitchen-v1", "PointMaze_UMaze-v3", "PointMaze_Medium-v3", "PointMaze_Large-v3",
}


def run_alone(code, *python_flags):
    """Run ``code`` in a fresh Python with ``dtp_course`` bare; returns (last stdout line as JSON, stderr)."""
    preamble = textwrap.dedent(f"""
        import json, sys, types
        package = types.ModuleType("dtp_course")
        package.__path__ = [{str(PACKAGE_DIR)!r}]
        sys.modules["dtp_course"] = package
    """)
    result = subprocess.run([sys.executable, *python_flags, "-c", preamble + textwrap.dedent(code)],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    return json.loads(result.stdout.strip().splitlines()[-1]), result.stderr


def test_importing_dtp_course_envs_registers_every_id_and_imports_no_simulator():
    report, _ = run_alone("""
        import dtp_course.envs
        import gymnasium as gym
        print(json.dumps({"registered": sorted(i for i in dtp_course.envs.ENVS if gym.spec(i) is not None),
                          "heavy": [m for m in ("pybullet", "mujoco", "gymnasium_robotics") if m in sys.modules]}))
    """)
    assert report["heavy"] == []
    assert set(report["registered"]) == EXPECTED_IDS


def test_envs_made_before_gymnasium_robotics_is_imported_work_silently():
    """A gymnasium-robotics id made first goes through its stand-in; no warning and nothing on stderr.

    Every warning is an error here, also the "Overriding environment" one that ``register_envs`` filters out for
    later imports of gymnasium-robotics: making an env must not need that filter (pytest, for one, resets filters).
    """
    report, stderr = run_alone("""
        import warnings
        import dtp_course.envs
        import gymnasium as gym
        warnings.simplefilter("error")
        made = {}
        for env_id in ("AdroitHandDoor-v1", "PointMaze_Large-v3", "dtp/Maze2d_UMaze-v0", "dtp/FrankaKitchen-v0",
                       "dtp/FrankaKitchenMixed-v0", "dtp/AdroitHandPen100-v1"):
            env = gym.make(env_id)
            observation, _ = env.reset(seed=0)
            made[env_id] = [type(env.unwrapped).__name__, env.spec.max_episode_steps, len(observation)]
            if "Kitchen" in env_id:
                made[env_id].append(sorted(env.unwrapped.tasks_to_complete))
            if env_id == "PointMaze_Large-v3":
                made[env_id].append(len(env.unwrapped.maze.maze_map))  # rows: gymnasium-robotics' LARGE_MAZE
            env.close()
        made["door spec after"] = gym.spec("AdroitHandDoor-v1").entry_point
        print(json.dumps(made))
    """, "-W", "error")
    assert stderr == ""
    assert report["AdroitHandDoor-v1"] == ["AdroitHandDoorEnv", 200, 39]
    assert report["PointMaze_Large-v3"][:2] == ["PointMazeEnv", 800] and report["PointMaze_Large-v3"][3] == 9
    assert report["dtp/Maze2d_UMaze-v0"] == ["PointMazeEnv", 300, 4]
    assert report["dtp/FrankaKitchen-v0"] == ["KitchenEnv", 400, 30,
                                              ["kettle", "light switch", "microwave", "slide cabinet"]]
    assert report["dtp/FrankaKitchenMixed-v0"] == ["KitchenEnv", 400, 30,
                                                   ["bottom burner", "kettle", "light switch", "microwave"]]
    assert report["dtp/AdroitHandPen100-v1"] == ["AdroitHandPenEnv", 100, 45]
    assert report["door spec after"] == GYMNASIUM_ROBOTICS_ENVS["AdroitHandDoor-v1"][0]  # its own spec now


def test_importing_gymnasium_robotics_later_replaces_the_stand_ins_without_warnings():
    report, _ = run_alone("""
        import warnings
        import dtp_course.envs
        import gymnasium as gym
        stand_ins = {i: gym.spec(i).entry_point for i in dtp_course.envs.robotics.GYMNASIUM_ROBOTICS_ENVS}
        with warnings.catch_warnings(record=True) as caught:  # -W always: every warning not filtered is caught
            import gymnasium_robotics
        print(json.dumps({"stand_ins": stand_ins, "warnings": [str(w.message) for w in caught],
                          "after": {i: gym.spec(i).entry_point for i in stand_ins}}))
    """, "-W", "always")
    assert all(entry.startswith("dtp_course.envs.robotics:") for entry in report["stand_ins"].values())
    assert [w for w in report["warnings"] if "Overriding environment" in w] == []
    assert report["after"] == {i: entry for i, (entry, _, _) in GYMNASIUM_ROBOTICS_ENVS.items()}


def test_stand_ins_have_gymnasium_robotics_steps_and_kwargs():
    import_gymnasium_robotics()  # its own specs are in the registry from here on
    for env_id, (entry_point, max_episode_steps, kwargs) in GYMNASIUM_ROBOTICS_ENVS.items():
        spec = gym.spec(env_id)
        assert (spec.entry_point, spec.max_episode_steps) == (entry_point, max_episode_steps), env_id
        assert {key: spec.kwargs[key] for key in kwargs} == kwargs, env_id
        assert set(spec.kwargs) - set(kwargs) <= {"maze_map"}, env_id  # the one kwarg the stand-ins leave out


def test_register_envs_is_idempotent_and_registers_the_listed_ids():
    before = {env_id: gym.spec(env_id) for env_id in ENVS}
    assert register_envs() == []
    assert all(gym.spec(env_id) is spec for env_id, spec in before.items())
    assert set(ENVS) == EXPECTED_IDS


def test_only_register_envs_calls_gym_register():
    calls = re.compile(r"\b(?:gym|gymnasium|registration)\.register\(|import[^\n]*\bregister\b")
    offenders = [str(path.relative_to(PACKAGE_DIR)) for path in PACKAGE_DIR.rglob("*.py")
                 if path != PACKAGE_DIR / "envs" / "__init__.py" and calls.search(path.read_text())]
    assert offenders == []
    assert calls.search((PACKAGE_DIR / "envs" / "__init__.py").read_text())  # the pattern does find it there
