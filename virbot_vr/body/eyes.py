"""What the robot's camera can see now: line of sight in the simulation's live geometry.

A thing is in view when it is in the room the camera is in, within :data:`RANGE`, inside
the camera's field of view, and a ray from the camera reaches it before anything else
(a closed cabinet's door, a wall, the furniture in front). Physics raycasts only: nothing
is rendered, so a physics-only simulation sees as well as a visual one.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..core.geometry import Pose
from ..house.scene import Scene
from ..house.sim import Sim

RANGE = 4.5
"""How far the camera recognises a thing, metres (a household object across a room)."""
ASPECT = 4.0 / 3.0
"""Width over height of the camera's picture: its horizontal field of view from the vertical."""
CAMERA = ((0.10, 0.0, 1.30), (1.5, 0.0, 0.7), 70.0)
"""(position, look-at point in the base frame, vertical field of view in degrees) when the
scene has no camera mounted on the robot."""
CLEARANCE = 0.25
"""Rays start this far out from the camera, past the robot's own head, metres."""
TILT = math.radians(30.0)
"""How far the head tilts down beyond the picture's lower edge: the robot looks down at a low
table in front of it (the book on the nightstand is 57 degrees below the eye from its stop)."""


@dataclass(frozen=True)
class View:
    """The robot's camera as mounted: where it sits on the base and how wide it sees."""

    position: tuple[float, float, float]
    """In the base frame (x forward), metres."""
    forward: tuple[float, float, float]
    """Unit vector of the optical axis, base frame."""
    half_width: float
    """Half the horizontal field of view, radians."""
    half_height: float
    """Half the vertical field of view, radians."""

    @classmethod
    def of(cls, scene: Scene) -> View:
        spec = scene.cameras.get("robot")
        pos, look, fov = (spec.position, spec.look_at, spec.fov) if spec is not None and spec.mount == "robot" \
            else (*CAMERA[:2], math.radians(CAMERA[2]))
        axis = np.subtract(look, pos)
        axis /= np.linalg.norm(axis)
        half_h = fov / 2
        return cls(tuple(map(float, pos)), tuple(map(float, axis)),  # type: ignore[arg-type]
                   math.atan(math.tan(half_h) * ASPECT), half_h)


def in_view(sim: Sim, view: View, truth: Mapping[str, str], hidden: frozenset[str]) -> dict[str, str]:
    """Of ``truth`` (thing -> where the simulation has it), the things the camera sees now,
    with their places. ``hidden``: cabinets whose door is shut (nothing inside them is seen,
    whatever a ray finds through a gap)."""
    scene = sim.scene
    base = sim.robot_pose
    eye = np.asarray(base.transform(view.position))
    axis = np.asarray(base.rotate(view.forward))
    here = scene.room_at(float(eye[0]), float(eye[1]))
    yaw = math.atan2(axis[1], axis[0])
    pitch = math.asin(max(-1.0, min(1.0, float(axis[2]))))
    seen = {}
    for name, place in truth.items():
        if place in hidden or scene.room_of.get(place) != here or name not in scene.objects:
            continue
        if _sees(sim, eye, yaw, pitch, view, name):
            seen[name] = place
    return seen


def people_in_view(sim: Sim, view: View) -> tuple[str, ...]:
    """The people (not the user) the camera sees now, in name order: their chest in the
    camera's room, within range and the field of view, and a ray reaching them first."""
    base = sim.robot_pose
    eye = np.asarray(base.transform(view.position))
    axis = np.asarray(base.rotate(view.forward))
    here = sim.scene.room_at(float(eye[0]), float(eye[1]))
    yaw = math.atan2(axis[1], axis[0])
    pitch = math.asin(max(-1.0, min(1.0, float(axis[2]))))
    return tuple(name for name, chest in sorted(sim.people_present().items())
                 if sim.scene.room_at(float(chest[0]), float(chest[1])) == here
                 and _sees_points(sim, eye, yaw, pitch, view, name, [np.asarray(chest)]))


def reaches(sim: Sim, eye: np.ndarray, point: np.ndarray) -> bool:
    """A ray from the camera gets to ``point`` (on a surface) before meeting anything else,
    the robot's own arm aside: the camera sees that spot."""
    ray = point - eye
    dist = float(np.linalg.norm(ray))
    return _clear(sim, eye, ray / dist, dist, None)


def _sees(sim: Sim, eye: np.ndarray, yaw: float, pitch: float, view: View, name: str) -> bool:
    """Some point of the thing (its middle, its top) is in the field of view and the first
    thing a ray to it meets is the thing itself."""
    pose: Pose = sim.object_pose(name)
    height = sim.scene.objects[name].kind.size[2]
    return _sees_points(sim, eye, yaw, pitch, view, name,
                        [np.asarray(pose.p) + (0.0, 0.0, lift) for lift in (0.0, 0.45 * height)])


def _sees_points(sim: Sim, eye: np.ndarray, yaw: float, pitch: float, view: View, name: str,
                 points: list[np.ndarray]) -> bool:
    """One of ``points`` (of ``name``) is in the field of view and a ray to it meets ``name`` first."""
    for target in points:
        ray = target - eye
        dist = float(np.linalg.norm(ray))
        if dist > RANGE or dist < 1e-6:
            continue
        d = ray / dist
        across = (math.atan2(d[1], d[0]) - yaw + math.pi) % (2 * math.pi) - math.pi
        up = math.asin(max(-1.0, min(1.0, float(d[2])))) - pitch
        if abs(across) > view.half_width or not -view.half_height - TILT <= up <= view.half_height:
            continue
        if _clear(sim, eye, d, dist, name):
            return True
    return False


def _clear(sim: Sim, eye: np.ndarray, d: np.ndarray, dist: float, name: str | None) -> bool:
    """The first thing along the ray from ``eye`` that is not the robot itself (its arm
    reaches out under the camera) is ``name``, or nothing short of it."""
    start = CLEARANCE
    for _ in range(6):
        if dist <= start:
            return True
        hit = sim.raycast(tuple(eye + d * start), tuple(d), dist - start + 0.05)
        if hit is None or hit.thing == name or start + hit.distance >= dist - 0.02:
            return True
        if hit.thing != "robot":
            return False
        start += hit.distance + 0.06  # past the arm (a ray starting inside it meets it at once)
    return False
