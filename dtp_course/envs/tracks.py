"""Closed race tracks: a centreline, two walls, and lap progress by arc length.

Each track is a closed centreline, sampled every ~5 cm, counter-clockwise.
The walls sit ``width / 2`` to the left and right of it. Progress along the
track is the arc length of the centreline point nearest the car plus its
projection on the local tangent, so a lap is ``length`` metres.

Shapes (all lengths in metres):

- ``"kidney"`` (training): a bean with one concave side, left and right turns.
- ``"oval"``: a stadium, two straights joined by half circles, left turns only.
- ``"lshape"``: an L-shaped circuit with five left corners and one right corner.
- ``"wavy"``: a circle whose radius wobbles five times per lap, tight S-bends.
"""

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..errors import InvalidInputError

TRACK_WIDTH = 2.0  # metres between the walls
SPACING = 0.05  # metres between centreline samples
WALL_HEIGHT = 0.5  # metres


@dataclass(frozen=True, repr=False)
class Track:
    """A closed track.

    Attributes
    ----------
    name : str
    centreline : ndarray of shape (n, 2), metres, evenly spaced, counter-clockwise
    tangents, normals : ndarray of shape (n, 2), unit vectors (normals point left)
    arc_length : ndarray of shape (n,), metres from the start point
    length : float, metres per lap
    width : float, metres between the walls
    """

    name: str
    centreline: np.ndarray
    tangents: np.ndarray
    normals: np.ndarray
    arc_length: np.ndarray
    length: float
    width: float

    def __repr__(self):
        return f"Track({self.name!r}, {self.length:.1f} m, width {self.width} m)"

    @property
    def left_wall(self):
        """ndarray of shape (n, 2): the wall on the driver's left."""
        return self.centreline + self.normals * self.width / 2

    @property
    def right_wall(self):
        return self.centreline - self.normals * self.width / 2

    def progress(self, xy):
        """Arc length (metres, in [0, length)) of the point ``xy`` (2,) projected on the centreline."""
        offsets = self.centreline - np.asarray(xy)[:2]
        nearest = int(np.argmin(np.einsum("ij,ij->i", offsets, offsets)))
        along = -offsets[nearest] @ self.tangents[nearest]
        return float((self.arc_length[nearest] + along) % self.length)

    def pose_at(self, s, lateral=0.0):
        """Position (2,) and heading (radians) at arc length ``s``, ``lateral`` metres left of the centre."""
        index = int(np.searchsorted(self.arc_length, s % self.length, side="right") - 1)
        xy = self.centreline[index] + lateral * self.normals[index]
        tangent = self.tangents[index]
        return xy, float(np.arctan2(tangent[1], tangent[0]))

    def wall_mesh(self, height=WALL_HEIGHT):
        """Both walls as one triangle mesh: vertices (m, 3) and triangle indices (k,), for pybullet."""
        vertices, indices = [], []
        for wall in (self.left_wall, self.right_wall):
            n, base = len(wall), len(vertices)
            for x, y in wall:
                vertices += [(x, y, 0.0), (x, y, height)]
            for i in range(n):
                j = (i + 1) % n
                b0, t0, b1, t1 = base + 2 * i, base + 2 * i + 1, base + 2 * j, base + 2 * j + 1
                indices += [b0, b1, t1, b0, t1, t0]
        return np.asarray(vertices, dtype=float), np.asarray(indices, dtype=np.int32)


def _chaikin(points, rounds):
    """Round a closed polygon's corners by Chaikin corner cutting (stays inside its hull)."""
    for _ in range(rounds):
        following = np.roll(points, -1, axis=0)
        points = np.stack([0.75 * points + 0.25 * following, 0.25 * points + 0.75 * following], axis=1).reshape(-1, 2)
    return points


def _resample(points, spacing=SPACING):
    """Evenly spaced samples (every ``spacing`` m) along a closed polyline."""
    closed = np.vstack([points, points[:1]])
    steps = np.linalg.norm(np.diff(closed, axis=0), axis=1)
    cumulative = np.concatenate([[0.0], np.cumsum(steps)])
    n = int(round(cumulative[-1] / spacing))
    s = np.linspace(0.0, cumulative[-1], n, endpoint=False)
    return np.column_stack([np.interp(s, cumulative, closed[:, 0]), np.interp(s, cumulative, closed[:, 1])])


def _polar(radius, n=720):
    theta = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    r = radius(theta)
    return np.column_stack([r * np.cos(theta), r * np.sin(theta)])


def _shape(name):
    if name == "kidney":
        return _polar(lambda t: 7.0 * (1 + 0.22 * np.cos(2 * t) - 0.12 * np.cos(3 * t)))
    if name == "oval":
        half_straight, radius = 6.0, 4.0
        top = np.column_stack([np.linspace(half_straight, -half_straight, 60), np.full(60, radius)])
        angles = np.linspace(np.pi / 2, 3 * np.pi / 2, 60)
        left = np.column_stack([-half_straight + radius * np.cos(angles), radius * np.sin(angles)])
        return np.vstack([top, left, -top, -left])
    if name == "lshape":
        corners = np.array([[0, 0], [16, 0], [16, 7], [7, 7], [7, 15], [0, 15]], dtype=float) - [6, 6]
        return _chaikin(_resample(corners, 4.0), 5)
    if name == "wavy":
        return _polar(lambda t: 8.0 * (1 + 0.09 * np.sin(5 * t)))
    raise InvalidInputError(f"unknown track {name!r}; choose from {list(TRACK_NAMES)}")


TRACK_NAMES = ("kidney", "oval", "lshape", "wavy")
TRAIN_TRACK = "kidney"


@lru_cache(maxsize=None)
def make_track(name, width=TRACK_WIDTH):
    """The :class:`Track` called ``name`` (one of ``TRACK_NAMES``)."""
    centreline = _resample(_shape(name))
    following = np.roll(centreline, -1, axis=0)
    previous = np.roll(centreline, 1, axis=0)
    tangents = following - previous
    tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    normals = np.column_stack([-tangents[:, 1], tangents[:, 0]])
    steps = np.linalg.norm(following - centreline, axis=1)
    arc_length = np.concatenate([[0.0], np.cumsum(steps)[:-1]])
    for array in (centreline, tangents, normals, arc_length):
        array.flags.writeable = False
    return Track(name, centreline, tangents, normals, arc_length, float(steps.sum()), width)
