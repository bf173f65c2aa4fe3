"""Record one episode of any policy in any env, with the env's info at every step.

``evaluate`` scores many episodes; the notebooks also want *what happened* in
one: the racecar's path, the drone's height over time. ``record_episode``
runs a demonstrator (``action = policy(observation)``) or a fitted policy
(``reset`` / ``act`` / ``observe``, as RWDTP, RCDTP and the d3rlpy baselines)
and keeps every reward and info.
"""

import numpy as np

__all__ = ["record_episode"]


def record_episode(policy, env, seed, target_return=None, track_pose=False):
    """Run one seeded episode of ``policy`` in ``env``.

    Parameters
    ----------
    policy : callable or object with ``reset``, ``act`` and ``observe``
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
    fitted = hasattr(policy, "act")
    if fitted:
        policy.reset(target_return)
    observation, info = env.reset(seed=seed)
    rewards, infos = [], [info]
    poses = [env.unwrapped.car_pose()] if track_pose else None
    terminated = truncated = False
    while not (terminated or truncated):
        action = policy.act(observation) if fitted else policy(observation)
        observation, reward, terminated, truncated, info = env.step(action)
        if fitted:
            policy.observe(reward)
        rewards.append(reward)
        infos.append(info)
        if track_pose:
            poses.append(env.unwrapped.car_pose())
    episode = {"rewards": np.asarray(rewards), "infos": infos, "terminated": terminated, "truncated": truncated}
    if track_pose:
        episode["poses"] = np.asarray(poses)
    return episode
