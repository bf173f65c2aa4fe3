"""A pybullet racecar on a closed track, after racecar_gym.

The MIT racecar from ``pybullet_data`` (``racecar/racecar.urdf``) drives
between two walls (:mod:`dtp_course.envs.tracks`). Every call of ``step``
holds the action for ``PHYSICS_STEPS_PER_ACTION`` physics steps of
``PHYSICS_DT`` seconds (20 Hz control).

- Observation, shape (101,): 100 lidar distances in metres (0 to 10, beams
  evenly over 270 degrees, right to left, from ``rayTestBatch``) then the
  forward speed in m/s.
- Action, shape (2,), in [-1, 1]: ``[steering, motor]``; steering x 0.45 rad is
  the front wheels' angle (positive turns left), motor x 60 rad/s the wheels'
  target speed (about 3 m/s at full throttle; negative reverses).
- Reward: the fraction of a lap gained along the centreline this step
  (negative when driving backwards); one lap in total is return 1.
- Termination: any contact between the car and a wall. Truncation: the time
  limit of the registered id (500 steps = 25 s).

Each ``reset`` rebuilds the world in the env's own pybullet client
(``BulletClient(DIRECT)``), so several envs coexist and an episode depends
only on its seed: the car starts at a uniformly random point of the lap,
up to 0.3 m off the centreline, its heading up to 0.15 rad off the track's.
"""

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .bullet import new_client

from .tracks import TRAIN_TRACK, make_track

PHYSICS_DT = 0.01  # seconds per physics step
PHYSICS_STEPS_PER_ACTION = 5  # 20 Hz control
N_BEAMS = 100
LIDAR_FOV = np.deg2rad(270.0)
LIDAR_RANGE = 10.0  # metres
LIDAR_LIFT = 0.07  # metres above the laser link, so the rays start outside its collision box
MAX_STEERING = 0.45  # radians at action +-1
MAX_WHEEL_SPEED = 60.0  # rad/s at action +-1
WHEEL_FORCE = 10.0  # N m, velocity-control force limit
WHEELS = (2, 3, 5, 7)
STEERING_HINGES = (4, 6)
LASER_LINK = 8
MAX_SPEED = 10.0  # m/s, bound of the speed entry of the observation
START_LATERAL, START_HEADING = 0.3, 0.15  # metres, radians


class RacecarEnv(gym.Env):
    """Race the MIT racecar around ``track`` (one of ``tracks.TRACK_NAMES``).

    Parameters
    ----------
    track : str
        Track name; the default is the training track ``"kidney"``.
    """

    metadata = {"render_modes": []}

    def __init__(self, track=TRAIN_TRACK):
        self.track = make_track(track)
        self.beam_angles = np.linspace(-LIDAR_FOV / 2, LIDAR_FOV / 2, N_BEAMS)
        low = np.append(np.zeros(N_BEAMS), -MAX_SPEED).astype(np.float32)
        high = np.append(np.full(N_BEAMS, LIDAR_RANGE), MAX_SPEED).astype(np.float32)
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)
        self._walls_mesh = self.track.wall_mesh()
        self._client = None

    # -- world -------------------------------------------------------------------------------------------------
    def _build_world(self, xy, heading):
        if self._client is None:
            self._client = new_client()
        import pybullet  # after new_client, which imports it quietly
        sim = self._client
        sim.resetSimulation()
        sim.setGravity(0, 0, -9.81)
        sim.setTimeStep(PHYSICS_DT)
        sim.loadURDF("plane.urdf")
        vertices, indices = self._walls_mesh
        walls_shape = sim.createCollisionShape(pybullet.GEOM_MESH, vertices=vertices, indices=indices)
        self._walls = sim.createMultiBody(baseMass=0, baseCollisionShapeIndex=walls_shape)
        orientation = sim.getQuaternionFromEuler([0, 0, heading])
        self._car = sim.loadURDF("racecar/racecar.urdf", [xy[0], xy[1], 0.05], orientation)
        for wheel in WHEELS:
            sim.changeDynamics(self._car, wheel, lateralFriction=1.0)

    def _lidar(self):
        sim = self._client
        laser = np.asarray(sim.getLinkState(self._car, LASER_LINK)[0])
        yaw = self._yaw()
        angles = yaw + self.beam_angles
        directions = np.column_stack([np.cos(angles), np.sin(angles), np.zeros(N_BEAMS)])
        starts = np.tile(laser + [0.0, 0.0, LIDAR_LIFT], (N_BEAMS, 1))
        hits = sim.rayTestBatch(starts.tolist(), (starts + LIDAR_RANGE * directions).tolist())
        return LIDAR_RANGE * np.array([hit[2] for hit in hits])

    def _yaw(self):
        sim = self._client
        orientation = sim.getBasePositionAndOrientation(self._car)[1]
        return sim.getEulerFromQuaternion(orientation)[2]

    def car_pose(self):
        """``(x, y, yaw)`` of the car: metres, metres, radians."""
        position = self._client.getBasePositionAndOrientation(self._car)[0]
        return float(position[0]), float(position[1]), float(self._yaw())

    def _speed(self):
        velocity = np.asarray(self._client.getBaseVelocity(self._car)[0][:2])
        yaw = self._yaw()
        return float(velocity @ [np.cos(yaw), np.sin(yaw)])

    def _observation(self):
        speed = np.clip(self._speed(), -MAX_SPEED, MAX_SPEED)
        return np.append(self._lidar(), speed).astype(np.float32)

    def _touches_wall(self):
        return len(self._client.getContactPoints(bodyA=self._car, bodyB=self._walls)) > 0

    # -- gymnasium API -----------------------------------------------------------------------------------------
    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        s = self.np_random.uniform(0.0, self.track.length)
        lateral = self.np_random.uniform(-START_LATERAL, START_LATERAL)
        xy, heading = self.track.pose_at(s, lateral)
        heading += self.np_random.uniform(-START_HEADING, START_HEADING)
        self._build_world(xy, heading)
        self._arc = self.track.progress(xy)
        self._laps = 0.0
        return self._observation(), self._info()

    def step(self, action):
        steering, motor = np.clip(np.asarray(action, dtype=float), -1.0, 1.0)
        sim = self._client
        import pybullet

        sim.setJointMotorControlArray(self._car, STEERING_HINGES, pybullet.POSITION_CONTROL,
                                      targetPositions=[steering * MAX_STEERING] * 2)
        sim.setJointMotorControlArray(self._car, WHEELS, pybullet.VELOCITY_CONTROL,
                                      targetVelocities=[motor * MAX_WHEEL_SPEED] * 4, forces=[WHEEL_FORCE] * 4)
        crashed = False
        for _ in range(PHYSICS_STEPS_PER_ACTION):
            sim.stepSimulation()
            if self._touches_wall():
                crashed = True
                break
        x, y, _ = self.car_pose()
        arc = self.track.progress((x, y))
        gained = (arc - self._arc + self.track.length / 2) % self.track.length - self.track.length / 2
        self._arc = arc
        reward = gained / self.track.length
        self._laps += reward
        return self._observation(), float(reward), crashed, False, self._info()

    def _info(self):
        return {"laps": self._laps, "arc_length": self._arc}

    def close(self):
        if self._client is not None:
            self._client.disconnect()
            self._client = None
