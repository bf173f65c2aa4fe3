"""A Crazyflie hovering in pybullet, after gym-pybullet-drones' ``HoverAviary``.

Numbers from the method sheet: mass 0.027 kg, arm 0.0397 m, inertia
(1.4e-5, 1.4e-5, 2.17e-5) kg m^2, thrust ``KF * rpm^2`` and yaw torque
``KM * rpm^2`` per rotor, 240 Hz physics, 30 Hz control, 8 s episodes.

- Action, shape (1,), in [-1, 1]: one command shared by the four motors,
  ``rpm = HOVER_RPM * (1 + 0.05 * a)`` (HoverAviary's ``ONE_D_RPM``).
- Observation, shape (27,): position (m), roll/pitch/yaw (rad), velocity
  (m/s), angular velocity (rad/s), then the last 15 actions (0.5 s at 30 Hz,
  oldest first). :class:`HoverGoalEnv` replaces z (entry 2) by
  ``z_target - z``.
- Reward: ``max(0, 2 - |target - position|^4)`` with target (0, 0, z_target).
- Truncation (HoverAviary calls leaving the box a truncation too): |x| or
  |y| > 1.5 m, z > 2 m, |roll| or |pitch| > 0.4 rad, or the 8 s time limit of
  the registered id (240 steps). Nothing terminates an episode: HoverAviary
  also ends it within 0.1 mm of the target, which a PD controller reaches
  after ~7 s, so that rule would only cut good episodes short; it is left out.

The drone starts at rest at (0, 0, 0.1125 m) plus up to 1 cm of seeded
jitter in z, so an episode depends only on its seed.
"""

from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .bullet import new_client

URDF = Path(__file__).parent / "assets" / "cf2x.urdf"
MASS = 0.027  # kg
ARM = 0.0397  # metres, centre to rotor
KF = 3.16e-10  # N / rpm^2
KM = 7.94e-12  # N m / rpm^2
GRAVITY = 9.8  # m/s^2
HOVER_RPM = np.sqrt(MASS * GRAVITY / (4 * KF))  # about 14468 rpm
ACTION_SCALE = 0.05  # rpm = HOVER_RPM * (1 + 0.05 a)
PHYSICS_HZ, CONTROL_HZ = 240, 30
PHYSICS_STEPS_PER_ACTION = PHYSICS_HZ // CONTROL_HZ
ACTION_BUFFER = CONTROL_HZ // 2  # 0.5 s of past actions in the observation
START_Z, START_JITTER = 0.1125, 0.01  # metres
XY_LIMIT, Z_LIMIT, TILT_LIMIT = 1.5, 2.0, 0.4  # metres, metres, radians
# X configuration: rotors at 45 degrees between the body axes; 0 and 2 spin one way, 1 and 3 the other.
ROTOR_POSITIONS = ARM / np.sqrt(2) * np.array([[1, -1, 0], [-1, -1, 0], [-1, 1, 0], [1, 1, 0]])
ROTOR_SPIN = np.array([-1, 1, -1, 1])
# Bounds of position (m), roll/pitch/yaw (rad), velocity (m/s), angular velocity (rad/s): far outside
# what an episode reaches before the truncation box (1.5 m, 2 m, 0.4 rad) ends it.
OBSERVATION_BOUNDS = np.repeat([5.0, np.pi, 20.0, 50.0], 3)


class HoverEnv(gym.Env):
    """Hover at ``(0, 0, z_target)``; the observation holds the absolute position."""

    metadata = {"render_modes": []}

    def __init__(self, z_target=1.0):
        self.z_target = float(z_target)
        high = np.concatenate([OBSERVATION_BOUNDS, np.ones(ACTION_BUFFER)]).astype(np.float32)
        self.observation_space = spaces.Box(-high, high, dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (1,), dtype=np.float32)
        self._client = None

    def _build_world(self, z):
        if self._client is None:
            self._client = new_client()
        import pybullet  # after new_client, which imports it quietly
        sim = self._client
        sim.resetSimulation()
        sim.setGravity(0, 0, -GRAVITY)
        sim.setTimeStep(1.0 / PHYSICS_HZ)
        sim.loadURDF("plane.urdf")
        self._drone = sim.loadURDF(str(URDF), [0, 0, z], flags=pybullet.URDF_USE_INERTIA_FROM_FILE)

    def _state(self):
        """Position (3,), roll/pitch/yaw (3,), velocity (3,), angular velocity (3,), as one (12,) array."""
        sim = self._client
        position, orientation = sim.getBasePositionAndOrientation(self._drone)
        velocity, angular_velocity = sim.getBaseVelocity(self._drone)
        return np.concatenate([position, sim.getEulerFromQuaternion(orientation), velocity, angular_velocity])

    def _observation(self, state):
        observation = np.concatenate([state, self._actions]).astype(np.float32)
        return np.clip(observation, self.observation_space.low, self.observation_space.high)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._build_world(START_Z + self.np_random.uniform(-START_JITTER, START_JITTER))
        self._actions = np.zeros(ACTION_BUFFER)
        state = self._state()
        return self._observation(state), {"z": float(state[2])}

    def _apply_rotors(self, rpm):
        import pybullet

        sim = self._client
        for position, force in zip(ROTOR_POSITIONS, KF * rpm**2):
            sim.applyExternalForce(self._drone, -1, [0, 0, force], position.tolist(), pybullet.LINK_FRAME)
        yaw_torque = float(np.sum(ROTOR_SPIN * KM * rpm**2))
        sim.applyExternalTorque(self._drone, -1, [0, 0, yaw_torque], pybullet.LINK_FRAME)

    def step(self, action):
        command = float(np.clip(np.asarray(action, dtype=float).reshape(-1)[0], -1.0, 1.0))
        rpm = np.full(4, HOVER_RPM * (1 + ACTION_SCALE * command))
        for _ in range(PHYSICS_STEPS_PER_ACTION):
            self._apply_rotors(rpm)  # pybullet clears external forces after every step
            self._client.stepSimulation()
        self._actions = np.append(self._actions[1:], command)
        state = self._state()
        distance = np.linalg.norm(np.array([0.0, 0.0, self.z_target]) - state[:3])
        reward = max(0.0, 2.0 - distance**4)
        x, y, z, roll, pitch = state[:5]
        truncated = bool(abs(x) > XY_LIMIT or abs(y) > XY_LIMIT or z > Z_LIMIT
                         or abs(roll) > TILT_LIMIT or abs(pitch) > TILT_LIMIT)
        return self._observation(state), float(reward), False, truncated, {"z": float(z)}

    def close(self):
        if self._client is not None:
            self._client.disconnect()
            self._client = None


class HoverGoalEnv(HoverEnv):
    """:class:`HoverEnv` whose observation holds ``z_target - z`` instead of z (entry 2).

    A policy that learned to hover at z = 1 from this observation can be asked
    to hover elsewhere by changing ``z_target`` alone.
    """

    def _observation(self, state):
        observation = super()._observation(state)
        observation[2] = self.z_target - state[2]
        return observation
