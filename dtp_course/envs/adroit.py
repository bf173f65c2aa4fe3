"""Adroit hand envs: gymnasium-robotics' ``AdroitHand{Door,Hammer,Relocate,Pen}-v1`` as D4RL uses them.

Door, hammer and relocate are gymnasium-robotics' own ids (200 steps, as in
D4RL). Pen is ``dtp/AdroitHandPen100-v1`` (``PEN_ENV_ID``): ``AdroitHandPen-v1``
cut to D4RL's 100 steps. All are registered by
:func:`dtp_course.envs.register_envs`, without importing gymnasium-robotics
until one is made (:mod:`.robotics`).

The success rule is DAPG's / D4RL's: ``info["success"]`` held for at least 25
steps of the episode (pen: 20), :func:`episode_success`. The scripted
controllers are :mod:`dtp_course.demonstrators.adroit`.
"""

import numpy as np

__all__ = ["PEN_ENV_ID", "TASKS", "episode_success"]

PEN_ENV_ID = "dtp/AdroitHandPen100-v1"  # AdroitHandPen-v1 cut to D4RL's 100 steps

# Task -> (gymnasium id, steps per episode as in D4RL, steps with info["success"] an episode needs).
TASKS = {
    "door": ("AdroitHandDoor-v1", 200, 25),
    "hammer": ("AdroitHandHammer-v1", 200, 25),
    "relocate": ("AdroitHandRelocate-v1", 200, 25),
    "pen": (PEN_ENV_ID, 100, 20),
}


def episode_success(successes, task):
    """DAPG/D4RL success: ``info["success"]`` held for at least the task's number of steps.

    Parameters
    ----------
    successes : sequence of bool
        ``info["success"]`` of each step of one episode.
    task : str
        A key of ``TASKS``.
    """
    return int(np.sum(successes)) >= TASKS[task][2]
