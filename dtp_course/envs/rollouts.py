"""Record one episode of any policy in any env, with the env's info at every step.

``evaluate`` scores many episodes; the notebooks also want *what happened* in
one: the racecar's path, the drone's height over time. ``record_episode`` is
:func:`dtp_course.rollout.run_episode` with the infos kept and, for the
racecar, the car's pose after every step.
"""

import numpy as np

from ..rollout import run_episode

__all__ = ["record_episode"]


def record_episode(policy, env, seed, target_return=None, track_pose=False):
    """Run one seeded episode of ``policy`` (a Policy or a Demonstrator) in ``env``.

    Parameters
    ----------
    policy : Policy (``reset`` / ``act`` / ``observe``) or Demonstrator (``action = policy(observation)``)
    env : gymnasium.Env (closed by the caller)
    seed : int, passed to ``env.reset``
    target_return : float, optional, for return-conditioned policies
    track_pose : bool
        Also record ``env.unwrapped.car_pose()`` after each step (racecar).

    Returns
    -------
    dict with ``rewards`` (T,), ``infos`` (list of T + 1 dicts, the reset's first),
    ``poses`` (T + 1, 3) when ``track_pose``, ``terminated`` and ``truncated`` (bool).
    """
    episode = run_episode(policy, env, seed, target_return=target_return, keep_infos=True,
                          on_step=(lambda e: e.unwrapped.car_pose()) if track_pose else None)
    record = {"rewards": episode.rewards, "infos": episode.infos, "terminated": episode.terminated,
              "truncated": bool(episode.truncations[-1])}
    if track_pose:
        record["poses"] = np.asarray(episode.extras)
    return record
