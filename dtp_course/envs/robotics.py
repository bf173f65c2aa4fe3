"""The gymnasium-robotics envs this course uses, made without importing gymnasium-robotics up front.

``import gymnasium_robotics`` is heavy (MuJoCo and every robotics env module,
about a second) and is what registers its ids with gymnasium. So
:func:`dtp_course.envs.register_envs` registers the ids we use itself, as
*stand-ins* with the max_episode_steps and kwargs gymnasium-robotics 1.4.2
gives them (``GYMNASIUM_ROBOTICS_ENVS``) but with entry points in this module:
``"dtp_course.envs.robotics:<id>"``. Making one of them imports
gymnasium-robotics (:func:`import_gymnasium_robotics`) and returns its own
class, called with its own default kwargs under ours (PointMaze's
``maze_map`` comes from there).

Two things happen on that import, and both are handled here:

* gymnasium-robotics registers all its ids again, and gymnasium warns
  "Overriding environment ... already in registry" for each id already in
  the registry. :func:`import_gymnasium_robotics` takes the stand-ins out
  first (their specs are replaced by gymnasium-robotics' own, which make the
  same envs), and ``register_envs`` ignores that warning for these ids, for
  code that imports ``gymnasium_robotics`` itself later.
* gymnasium-robotics prints a notice to stderr about the *Dense* Adroit
  rewards (changed in its 1.2.1); :func:`import_gymnasium_robotics` keeps it
  silent.

So the first env made from a stand-in has ``env.spec.entry_point ==
"dtp_course.envs.robotics:<id>"``; every env made after the import has
gymnasium-robotics' own spec, which is also what Minari records (it reads the
registry when a dataset is written).
"""

import contextlib
import io
import sys

from gymnasium.envs.registration import load_env_creator, registry

from ..errors import DTPError

__all__ = ["GYMNASIUM_ROBOTICS_ENVS", "ENTRY_POINT_PREFIX", "import_gymnasium_robotics", "is_stand_in"]

ENTRY_POINT_PREFIX = f"{__name__}:"

# id -> (gymnasium-robotics 1.4.2's entry point, max_episode_steps, kwargs) as its register_robotics_envs() registers
# them, for the ids this course makes (PointMaze: only the three mazes D4RL's maze2d has; its maze_map kwarg is left
# out: it is gymnasium-robotics' own default when the env is made here).
GYMNASIUM_ROBOTICS_ENVS = {
    "AdroitHandDoor-v1": ("gymnasium_robotics.envs.adroit_hand.adroit_door:AdroitHandDoorEnv", 200,
                          {"reward_type": "dense"}),
    "AdroitHandHammer-v1": ("gymnasium_robotics.envs.adroit_hand.adroit_hammer:AdroitHandHammerEnv", 200,
                            {"reward_type": "dense"}),
    "AdroitHandRelocate-v1": ("gymnasium_robotics.envs.adroit_hand.adroit_relocate:AdroitHandRelocateEnv", 200,
                              {"reward_type": "dense"}),
    "AdroitHandPen-v1": ("gymnasium_robotics.envs.adroit_hand.adroit_pen:AdroitHandPenEnv", 200,
                         {"reward_type": "dense"}),
    "FrankaKitchen-v1": ("gymnasium_robotics.envs.franka_kitchen:KitchenEnv", 280, {}),
    "PointMaze_UMaze-v3": ("gymnasium_robotics.envs.maze.point_maze:PointMazeEnv", 300, {"reward_type": "sparse"}),
    "PointMaze_Medium-v3": ("gymnasium_robotics.envs.maze.point_maze:PointMazeEnv", 600, {"reward_type": "sparse"}),
    "PointMaze_Large-v3": ("gymnasium_robotics.envs.maze.point_maze:PointMazeEnv", 800, {"reward_type": "sparse"}),
}


def is_stand_in(env_id):
    """True if ``env_id`` is registered with one of this module's entry points (not gymnasium-robotics' own)."""
    spec = registry.get(env_id)
    return spec is not None and isinstance(spec.entry_point, str) and spec.entry_point.startswith(ENTRY_POINT_PREFIX)


def import_gymnasium_robotics():
    """The ``gymnasium_robotics`` module, imported once: quietly, and without overriding-registration warnings.

    The stand-ins of ``GYMNASIUM_ROBOTICS_ENVS`` are taken out of the registry
    before the import, which registers gymnasium-robotics' own specs for them;
    any stand-in it did not register is put back.
    """
    module = sys.modules.get("gymnasium_robotics")
    if module is not None:
        return module
    stand_ins = {env_id: registry.pop(env_id) for env_id in GYMNASIUM_ROBOTICS_ENVS if is_stand_in(env_id)}
    try:
        with contextlib.redirect_stderr(io.StringIO()):  # its notice about the Dense Adroit rewards
            import gymnasium_robotics
    finally:
        for env_id, spec in stand_ins.items():
            registry.setdefault(env_id, spec)
    return gymnasium_robotics


def __getattr__(name):
    """Entry point ``"dtp_course.envs.robotics:<id>"``: a maker of gymnasium-robotics' env for ``<id>``.

    It calls gymnasium-robotics' class for ``<id>`` with its registered kwargs
    (for example PointMaze's ``maze_map``), updated with the kwargs it is given.
    """
    if name not in GYMNASIUM_ROBOTICS_ENVS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    import_gymnasium_robotics()
    if is_stand_in(name):
        raise DTPError(f"the installed gymnasium-robotics does not register {name!r}; "
                       "install the version in environment.txt (1.4.2)")
    spec = registry[name]  # gymnasium-robotics' own now
    env_class = load_env_creator(spec.entry_point)
    defaults = dict(spec.kwargs)

    def make(**kwargs):
        return env_class(**{**defaults, **kwargs})

    make.__name__ = make.__qualname__ = env_class.__name__
    make.__doc__ = f"gymnasium-robotics' {env_class.__name__} with the kwargs of {name!r}, updated by ``kwargs``."
    make.metadata = env_class.metadata  # gym.make reads the render modes from the entry point
    return make
