"""Poses as plain numbers: positions in metres, quaternions w-x-y-z, angles in radians.

The scene, the trajectories, the user simulator and perception all reason about poses; this
module holds the few formulas they share so that none of them needs the simulator's types.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np

Vec = np.ndarray
Point = Sequence[float] | np.ndarray
"""A position or direction as callers hold it: a tuple from a data file or an array from numpy."""


@dataclass(frozen=True)
class Pose:
    """A rigid transform: where a frame is (metres) and how it is turned (w, x, y, z)."""

    p: tuple[float, float, float] = (0.0, 0.0, 0.0)
    q: tuple[float, float, float, float] = (1.0, 0.0, 0.0, 0.0)

    @classmethod
    def of(cls, p: Iterable[float], q: Iterable[float] = (1.0, 0.0, 0.0, 0.0)) -> Pose:
        return cls(tuple(map(float, p)), tuple(map(float, q)))  # type: ignore[arg-type]

    @classmethod
    def from_list(cls, values: Point) -> Pose:
        """From a trajectory's ``[x, y, z, qw, qx, qy, qz]``."""
        return cls.of(values[:3], values[3:7])

    def to_list(self, digits: int = 4) -> list[float]:
        return [round(v, digits) + 0.0 for v in (*self.p, *self.q)]

    @property
    def position(self) -> Vec:
        return np.array(self.p)

    def rotate(self, v: Point) -> Vec:
        return quat_rotate(self.q, v)

    def transform(self, v: Point) -> Vec:
        """A point given in this frame, in the parent frame."""
        moved: Vec = self.rotate(v) + self.position
        return moved

    def __mul__(self, other: Pose) -> Pose:
        return Pose.of(self.transform(other.p), quat_mul(self.q, other.q))

    def inverse(self) -> Pose:
        qi = quat_conj(self.q)
        return Pose.of(-quat_rotate(qi, self.p), qi)

    def axis(self, i: int) -> Vec:
        """The frame's i-th axis (0 = x, the finger or gaze direction) in the parent frame."""
        e = [0.0, 0.0, 0.0]
        e[i] = 1.0
        return self.rotate(e)


def quat_mul(a: Point, b: Point) -> tuple[float, float, float, float]:
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


def quat_conj(q: Point) -> tuple[float, float, float, float]:
    return (q[0], -q[1], -q[2], -q[3])


def quat_rotate(q: Point, v: Point) -> Vec:
    """``v`` turned by ``q`` (plain floats: numpy's cross costs more than the whole formula)."""
    w, x, y, z = q
    vx, vy, vz = float(v[0]), float(v[1]), float(v[2])
    tx, ty, tz = 2.0 * (y * vz - z * vy), 2.0 * (z * vx - x * vz), 2.0 * (x * vy - y * vx)
    return np.array((vx + w * tx + y * tz - z * ty, vy + w * ty + z * tx - x * tz, vz + w * tz + x * ty - y * tx))


def quat_about(axis: Point, angle: float) -> tuple[float, float, float, float]:
    """Rotation by ``angle`` radians about a unit ``axis``."""
    s = math.sin(angle / 2.0)
    return (math.cos(angle / 2.0), axis[0] * s, axis[1] * s, axis[2] * s)


def yaw_quat(yaw: float) -> tuple[float, float, float, float]:
    return quat_about((0.0, 0.0, 1.0), yaw)


def yaw_of(q: Sequence[float]) -> float:
    """The turn about +z of the rotation ``q`` (w, x, y, z), radians: :func:`yaw_quat` undone."""
    return math.atan2(2 * (q[0] * q[3] + q[1] * q[2]), 1 - 2 * (q[2] ** 2 + q[3] ** 2))


def quat_look(forward: Point, up: Point = (0.0, 0.0, 1.0)) -> tuple[float, float, float, float]:
    """The turn whose +x points along ``forward`` and whose +z is as near ``up`` as it can be."""
    f = np.asarray(forward, dtype=float)
    f = f / np.linalg.norm(f)
    u = np.asarray(up, dtype=float)
    left = np.cross(u, f)
    if np.linalg.norm(left) < 1e-9:
        left = np.cross((1.0, 0.0, 0.0) if abs(f[0]) < 0.9 else (0.0, 1.0, 0.0), f)
    left /= np.linalg.norm(left)
    z = np.cross(f, left)
    return matrix_to_quat(np.column_stack((f, left, z)))


def matrix_to_quat(m: np.ndarray) -> tuple[float, float, float, float]:
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        q = (0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s)
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        q = ((m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s)
    elif m[1, 1] > m[2, 2]:
        s = math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        q = ((m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s)
    else:
        s = math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        q = ((m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s)
    n = math.sqrt(sum(c * c for c in q))
    sign = 1.0 if q[0] >= 0 else -1.0
    return tuple(sign * c / n for c in q)  # type: ignore[return-value]


def angle_between(a: Point, b: Point) -> float:
    va, vb = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    c = float(np.dot(va, vb) / (np.linalg.norm(va) * np.linalg.norm(vb)))
    return math.acos(max(-1.0, min(1.0, c)))


def slerp(a: Point, b: Point, s: float) -> tuple[float, float, float, float]:
    qa = np.asarray(a, dtype=float)
    qb = np.asarray(b, dtype=float)
    d = float(np.dot(qa, qb))
    if d < 0:
        qb, d = -qb, -d
    if d > 0.9995:
        q = qa + s * (qb - qa)
    else:
        th = math.acos(d)
        q = (math.sin((1 - s) * th) * qa + math.sin(s * th) * qb) / math.sin(th)
    q = q / np.linalg.norm(q)
    return tuple(float(c) for c in q)  # type: ignore[return-value]


class Corners(Protocol):
    """An axis-aligned box as its two opposite corners (the scene's ``Box3`` is one)."""

    @property
    def lo(self) -> Sequence[float]: ...

    @property
    def hi(self) -> Sequence[float]: ...


def facing_samples(box: Corners, eye: Point, n: int = 4, inset: float = 0.15,
                   grazing: float = 0.2) -> np.ndarray:
    """Points on the faces of ``box`` that face ``eye`` (not seen edge-on), an n x n grid
    on each, kept ``inset`` of the face's size from its rim and 1 cm out from it."""
    lo, hi, e = np.asarray(box.lo, dtype=float), np.asarray(box.hi, dtype=float), np.asarray(eye, dtype=float)
    grid = np.linspace(inset, 1.0 - inset, n)
    u, v = (g.ravel() for g in np.meshgrid(grid, grid))
    out = []
    for axis in range(3):
        for side, normal in ((lo, -1.0), (hi, 1.0)):
            centre = (lo + hi) / 2
            centre[axis] = side[axis]
            to_eye = e - centre
            if normal * to_eye[axis] <= grazing * float(np.linalg.norm(to_eye)):
                continue
            a, b = (i for i in range(3) if i != axis)
            pts = np.empty((len(u), 3))
            pts[:, axis] = side[axis] + normal * 0.01
            pts[:, a] = lo[a] + u * (hi[a] - lo[a])
            pts[:, b] = lo[b] + v * (hi[b] - lo[b])
            out.append(pts)
    return np.vstack(out) if out else np.empty((0, 3))


def segments_blocked(eye: Point, points: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """For each point, whether the segment from ``eye`` to it enters one of the boxes
    (rows of ``lo``/``hi``) on the way: a slab test, all pairs at once."""
    if not len(points) or not len(lo):
        return np.zeros(len(points), dtype=bool)
    e = np.asarray(eye, dtype=float)
    d = points[:, None, :] - e
    d = np.where(np.abs(d) < 1e-12, 1e-12, d)
    t1, t2 = (lo[None] - e) / d, (hi[None] - e) / d
    enter = np.minimum(t1, t2).max(axis=2)
    leave = np.maximum(t1, t2).min(axis=2)
    blocked: np.ndarray = ((enter < leave) & (enter > 0.0) & (enter < 0.999)).any(axis=1)
    return blocked


def unit(v: np.ndarray) -> np.ndarray:
    """``v`` (a vector, or rows of them) scaled to length 1."""
    v = np.asarray(v, dtype=float)
    scaled: np.ndarray = v / np.linalg.norm(v, axis=-1, keepdims=True)
    return scaled


def angles_from(eye: Point, points: np.ndarray, direction: Point) -> np.ndarray:
    """Angle (radians) between ``direction`` and the line from ``eye`` to each point."""
    v = np.asarray(points, dtype=float) - np.asarray(eye, dtype=float)
    d = np.asarray(direction, dtype=float)
    cos = (v @ d) / (np.linalg.norm(v, axis=1) * np.linalg.norm(d))
    angles: np.ndarray = np.arccos(np.clip(cos, -1.0, 1.0))
    return angles


def min_jerk(s: float) -> float:
    """The smooth 0..1 profile of a human reach or a robot's short move (zero speed and
    acceleration at both ends)."""
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10 - 15 * s + 6 * s * s)
