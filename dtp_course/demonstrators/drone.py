"""A detuned PD hover controller for ``dtp/HoverGoal-v0``.

It reads the goal-conditioned observation (entry 2 is ``z_target - z``,
entry 8 the vertical velocity) and commands ``a = kp * (z_target - z) -
kd * vz``, clipped to [-1, 1]. The expert uses well-tuned gains; the data
demonstrator draws weaker gains per episode (slow, overshooting climbs) and
adds Gaussian action noise, so its returns spread below the expert's.
"""

import numpy as np

EXPERT_GAINS = (2.0, 1.6)  # kp (1/m), kd (s/m)


class HoverPD:
    """``action = HoverPD(kp, kd)(observation)`` on the goal-conditioned hover observation."""

    def __init__(self, kp=EXPERT_GAINS[0], kd=EXPERT_GAINS[1]):
        self.kp = kp
        self.kd = kd

    def __repr__(self):
        return f"HoverPD(kp={self.kp}, kd={self.kd})"

    def start_episode(self, rng=None):
        return self

    def __call__(self, observation):
        command = self.kp * observation[2] - self.kd * observation[8]
        return np.clip(np.array([command], dtype=np.float32), -1.0, 1.0)


class DetunedHoverPD:
    """A PD with gains drawn per episode from ``kp_range`` and ``kd_range``, plus action noise of std ``sigma``."""

    def __init__(self, kp_range=(0.3, 1.5), kd_range=(0.0, 0.8), sigma=0.3):
        self.kp_range = kp_range
        self.kd_range = kd_range
        self.sigma = sigma
        self.rng = np.random.default_rng(0)
        self.controller = HoverPD()

    def __repr__(self):
        return f"DetunedHoverPD(kp_range={self.kp_range}, kd_range={self.kd_range}, sigma={self.sigma})"

    def start_episode(self, rng):
        self.rng = rng
        self.controller = HoverPD(rng.uniform(*self.kp_range), rng.uniform(*self.kd_range))
        return self

    def __call__(self, observation):
        action = self.controller(observation) + self.sigma * self.rng.standard_normal(1)
        return np.clip(action, -1.0, 1.0).astype(np.float32)
