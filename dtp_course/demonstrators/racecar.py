"""A lidar demonstrator for ``dtp/Racecar-v0``: pure pursuit towards the widest gap.

The controller sees only the observation (100 lidar distances + speed), so it
drives any track. It picks the farthest free point among the forward beams
(distances smoothed over neighbouring beams), steers towards it with the pure
pursuit law ``delta = atan(2 * wheelbase * sin(alpha) / lookahead)``, adds a
term that keeps it between the walls (left minus right distance), and slows
down when the way ahead is short. With Gaussian action noise it gives the
suboptimal data of ``dtp/racecar/train-track-v0``, crashes included.
"""

import numpy as np

from ..envs.racecar import LIDAR_FOV, MAX_STEERING, N_BEAMS

WHEELBASE = 0.325  # metres, racecar.urdf front to rear axle
LOOKAHEAD = 3.0  # metres, at most
CENTRING_GAIN = 0.15  # radians of steering per metre of (left - right) distance
FORWARD_SECTOR = np.deg2rad(70.0)  # gap search in +- this angle
SMOOTHING = 9  # beams in the moving average
CRUISE_MOTOR, MIN_MOTOR = 0.9, 0.45
SLOW_DOWN_DISTANCE = 5.0  # metres ahead below which the car slows


class GapPursuit:
    """``action = GapPursuit()(observation)``: ``[steering, motor]`` in [-1, 1]."""

    def __init__(self):
        self.beam_angles = np.linspace(-LIDAR_FOV / 2, LIDAR_FOV / 2, N_BEAMS)
        self._forward = np.abs(self.beam_angles) <= FORWARD_SECTOR
        self._left = int(np.argmin(np.abs(self.beam_angles - np.pi / 2)))
        self._right = int(np.argmin(np.abs(self.beam_angles + np.pi / 2)))
        self._ahead = int(np.argmin(np.abs(self.beam_angles)))

    def __repr__(self):
        return "GapPursuit()"

    def start_episode(self, rng=None):
        return self

    def __call__(self, observation):
        distances = np.asarray(observation[:N_BEAMS], dtype=float)
        smooth = np.convolve(distances, np.ones(SMOOTHING) / SMOOTHING, mode="same")
        candidates = np.where(self._forward, smooth, -np.inf)
        target = int(np.argmax(candidates))
        alpha = self.beam_angles[target]
        lookahead = min(distances[target], LOOKAHEAD)
        delta = np.arctan(2 * WHEELBASE * np.sin(alpha) / lookahead)
        delta += CENTRING_GAIN * (distances[self._left] - distances[self._right])
        ahead = distances[self._ahead - 2:self._ahead + 3].min()
        motor = MIN_MOTOR + (CRUISE_MOTOR - MIN_MOTOR) * min(1.0, ahead / SLOW_DOWN_DISTANCE)
        return np.array([np.clip(delta / MAX_STEERING, -1, 1), motor], dtype=np.float32)
