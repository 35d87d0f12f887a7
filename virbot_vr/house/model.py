"""The house's parts as frozen values: kinds of things and the things placed, rooms, walls,
places, cameras, people, the avatar, lights and the simulation's parameters.

:func:`~.loader.load_scene` makes them from ``scene.toml`` and :class:`~.scene.Scene` holds
them; everything here is a plain value (a placed thing's door and box geometry included), so
the simulator, the user simulator and perception share one description of the house.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..core.geometry import Point, Pose, quat_about

Vec3 = tuple[float, float, float]
Colour = tuple[float, float, float]


@dataclass(frozen=True)
class Part:
    """One primitive of a body, in the body's frame."""

    shape: str
    """box, cylinder (standing along z) or sphere (people's heads)."""
    centre: Vec3
    """Metres, in the body frame."""
    size: Vec3
    """Full extents in metres (a cylinder: diameter, diameter, height)."""
    colour: Colour


@dataclass(frozen=True)
class DoorSpec:
    """A revolute door on the front of a cabinet, with a vertical bar handle."""

    hinge: str
    """left or right, as seen from in front."""
    thickness: float
    max_angle: float
    """Radians the door opens at most."""
    handle_height: float
    handle_length: float
    handle_colour: Colour

    @property
    def side(self) -> float:
        """-1 for a hinge on the left (-x) edge, +1 on the right."""
        return -1.0 if self.hinge == "left" else 1.0


@dataclass(frozen=True)
class Kind:
    """What a kind of thing looks like; furniture kinds are static, object kinds dynamic."""

    name: str
    shape: str
    size: Vec3
    """Width (x), depth (y), height (z), metres."""
    colour: Colour
    mass: float
    """Kilograms (objects only)."""
    pours: bool
    parts: tuple[Part, ...]
    """The static body, in the kind's frame (origin at the footprint centre on the floor,
    except objects, whose origin is their centre)."""
    shelves: tuple[float, ...]
    """Heights of the surfaces a cabinet holds things on: its floor first."""
    door: DoorSpec | None
    aim: str
    """Where people point at it: "top" (the middle of its top) or "centre"."""

    def door_parts(self) -> tuple[Part, Part]:
        """(panel, handle) in the door's frame: origin on the hinge axis at the floor."""
        assert self.door is not None
        w, _, h = self.size
        d = self.door
        panel = Part("box", (-d.side * w / 2, 0.0, h / 2), (w, d.thickness, h), self.colour)
        handle = Part("box", (-d.side * (w - 0.07), -d.thickness / 2 - 0.03, d.handle_height),
                      (0.025, 0.025, d.handle_length), d.handle_colour)
        return panel, handle

    def hinge_point(self) -> Vec3:
        """Where the hinge axis meets the floor, in the kind's frame."""
        assert self.door is not None
        w, dpt, _ = self.size
        return (self.door.side * w / 2, -dpt / 2 - self.door.thickness / 2, 0.0)


@dataclass(frozen=True)
class Placed:
    """An instance: a furniture item or an object, with its kind and pose."""

    name: str
    kind: Kind
    room: str
    pose: Pose
    """Furniture: the footprint centre on the floor; objects: the body's centre."""
    support: str
    """What it stands on or in (objects); empty for furniture."""
    inside: bool

    @property
    def is_object(self) -> bool:
        return self.kind.mass > 0

    def door_pose(self, angle: float = 0.0) -> Pose:
        """The door frame in the world when the door is open by ``angle`` radians."""
        assert self.kind.door is not None
        hinge = self.pose * Pose.of(self.kind.hinge_point())
        return hinge * Pose.of((0, 0, 0), quat_about((0, 0, 1), self.kind.door.side * angle))

    def handle_point(self, angle: float = 0.0) -> np.ndarray:
        """The handle's middle in the world, door open by ``angle`` radians."""
        return self.door_pose(angle).transform(self.kind.door_parts()[1].centre)

    def door_angle_of(self, point: Sequence[float]) -> float:
        """The opening angle that puts the handle nearest ``point`` (a hand pulling it)."""
        hinge = self.door_pose(0.0)
        local = hinge.inverse().transform(point)
        rest = self.kind.door_parts()[1].centre
        a = math.atan2(local[1], local[0]) - math.atan2(rest[1], rest[0])
        a = (a + math.pi) % (2 * math.pi) - math.pi
        return self.kind.door.side * a  # type: ignore[union-attr]


@dataclass(frozen=True)
class Box3:
    """An axis-aligned box in the world, metres."""

    lo: Vec3
    hi: Vec3

    def contains(self, p: Point, margin: float = 0.0) -> bool:
        return all(self.lo[i] - margin <= p[i] <= self.hi[i] + margin for i in range(3))

    def holds_xy(self, p: Point, margin: float = 0.0) -> bool:
        return all(self.lo[i] - margin <= p[i] <= self.hi[i] + margin for i in range(2))


@dataclass(frozen=True)
class Room:
    name: str
    rect: tuple[float, float, float, float]
    """x_min, y_min, x_max, y_max, metres."""

    def holds(self, x: float, y: float) -> bool:
        x0, y0, x1, y1 = self.rect
        return x0 <= x < x1 and y0 <= y < y1


@dataclass(frozen=True)
class Wall:
    start: tuple[float, float]
    end: tuple[float, float]
    gaps: tuple[tuple[float, float], ...]

    def pieces(self) -> list[tuple[float, float, float, float]]:
        """The solid stretches as (x0, y0, x1, y1), the gaps left out."""
        axis = 0 if self.start[1] == self.end[1] else 1
        a, b = sorted((self.start[axis], self.end[axis]))
        cuts = [a]
        for g0, g1 in sorted(self.gaps):
            cuts += [g0, g1]
        cuts.append(b)
        out = []
        for s, e in zip(cuts[::2], cuts[1::2]):
            if e - s > 1e-6:
                if axis == 0:
                    out.append((s, self.start[1], e, self.start[1]))
                else:
                    out.append((self.start[0], s, self.start[0], e))
        return out


@dataclass(frozen=True)
class Place:
    """A node of the topological map."""

    name: str
    xy: tuple[float, float]
    room: str
    stop: str
    """The furniture item this is the stop in front of, or empty."""
    door: bool
    radius: float
    """How near (m) a head must be to count as at this stop."""
    mark: bool = False
    """A location with no body (an arena's entrance): the place stands for it."""


@dataclass(frozen=True)
class Camera:
    name: str
    position: Vec3
    look_at: Vec3
    up: Vec3
    fov: float
    """Vertical field of view, radians."""
    mount: str
    """"" (fixed in the world), "robot" or "head"; position/look_at are then in that frame."""


@dataclass(frozen=True)
class Clothing:
    """What a person wears, in the atoms of docs/gpsr.md (the lexicon's [describe] keys)."""

    colour: str
    """A colour atom: red, gray..."""
    garment: str
    """A garment atom: t-shirt, coat..."""


@dataclass(frozen=True)
class Person:
    name: str
    eye_height: float
    speed: float
    """Walking speed, m/s."""
    colour: Colour
    clothing: Clothing | None = None
    """None: a figure of the kitchen's kind (a head over a body in ``colour``); else drawn
    with a torso, arms and legs, the torso in the clothing's colour and garment."""
    asks: str = ""
    """The quiz question they ask when the robot asks for theirs ("" for none)."""


@dataclass(frozen=True)
class Avatar:
    head_radius: float
    hand_size: Vec3
    skin_colour: Colour
    grab_radius: float
    grip_closed: float
    seated_drop: float
    """How much lower (m) the eyes are when sitting."""
    body_size: tuple[float, float]
    """Diameter and height (m) of the body drawn under the head."""
    body_colour: Colour
    glasses_colour: Colour


@dataclass(frozen=True)
class Lights:
    ambient: Colour
    sun_direction: Vec3
    sun_colour: Colour
    """RGB intensities (may exceed 1)."""
    shadow: bool
    shadow_map: int
    """Pixels along a side of the sun's shadow map."""
    lamps: tuple[tuple[Vec3, Colour], ...]
    """(position in metres, RGB intensity) of each point light."""


@dataclass(frozen=True)
class PhysicsParams:
    door_stiffness: float
    """N m/rad: the drive turning a door towards the hand on its handle."""
    door_damping: float
    door_force: float
    hinge_damping: float


@dataclass(frozen=True)
class PerceptionParams:
    """Thresholds perception reads the simulation with (see [perception] in scene.toml)."""

    room_dwell: float
    stop_dwell: float
    point_dwell: float
    point_min_arm: float
    point_max_down: float
    """Radians."""
    point_finger: float
    """Radians."""
    point_steady: float
    point_window: float
    point_reach: float
    point_cone: float
    """Radians."""
    point_sigma: float
    """Radians."""
    point_room_prior: float
    finger_weight: float
    gaze_cone: float
    """Radians."""
    gaze_weight: float
    handle_near: float
    door_moved: float
    """Radians."""
    pour_tilt: float
    """Radians."""
    pour_reach: float
    pour_dwell: float
    settle_timeout: float


@dataclass(frozen=True)
class RobotSpec:
    parts: tuple[Part, ...]
    hand: Vec3
    hand_size: Vec3
    hand_colour: Colour
    faces: Mapping[str, tuple[Part, ...]] = field(default_factory=dict)
    """Expression -> the parts (eyes, mouth) drawn on the head for it."""
    team: Mapping[str, str] = field(default_factory=dict)
    """What the robot knows of its team (name, country, affiliation): a team sets its own."""


@dataclass(frozen=True)
class Start:
    agent: str
    at: str
    seated: bool
    yaw: float
    """Radians."""
    pose: str = ""
    """A pose atom (standing, sitting, lying) when the scene says one; "" otherwise."""
    gesture: str = ""
    """A gesture atom (waving, pointing-left...), "" for none."""


@dataclass(frozen=True)
class PersonFacts:
    """What is true of a person at the start (ground truth for scoring GPSR answers; the
    robot itself learns it only by looking)."""

    name: str
    room: str
    at: str
    """The place node they are at (a location's stop, a room)."""
    pose: str
    gesture: str
    """"" for none."""
    colour: str
    garment: str

    def describe(self) -> str:
        """One line: ``robin: sofa (living-room), sitting, waving, red coat``."""
        gesture = self.gesture or "no gesture"
        return f"{self.name}: {self.at} ({self.room}), {self.pose}, {gesture}, {self.colour} {self.garment}"


@dataclass(frozen=True)
class Limb:
    """An arm of a figure: a pivot at the shoulder, turned by the gesture, and its parts."""

    side: str
    """left or right (the person's own)."""
    shoulder: Pose
    """In the figure's frame; the arm hangs along the pivot's -z at rest."""
    parts: tuple[Part, ...]
    """In the pivot's frame."""


@dataclass(frozen=True)
class Figure:
    """A person other than the user as drawn and simulated: a body and (for people with
    clothing) two arms, in the frame :meth:`~.scene.Scene.figure_pose` puts in the world."""

    body: tuple[Part, ...]
    limbs: tuple[Limb, ...]
    chest: Vec3
    """Where one points at them, in the figure's frame."""


def world_box(pose: Pose, parts: Sequence[Part]) -> Box3:
    pts = []
    for part in parts:
        c, s = np.array(part.centre), np.array(part.size) / 2
        for dx in (-1, 1):
            for dy in (-1, 1):
                for dz in (-1, 1):
                    pts.append(pose.transform(c + s * (dx, dy, dz)))
    a = np.array(pts)
    lo, hi = a.min(axis=0), a.max(axis=0)
    return Box3(tuple(float(v) for v in lo), tuple(float(v) for v in hi))  # type: ignore[arg-type]


def top_under(holder: Placed, xy: tuple[float, float]) -> float | None:
    """The highest surface of a furniture item over a floor point."""
    best = None
    for part in holder.kind.parts:
        b = world_box(holder.pose, (part,))
        if b.holds_xy((*xy, 0.0)) and (best is None or b.hi[2] > best):
            best = b.hi[2]
    return best
