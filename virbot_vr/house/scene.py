"""The house as one value: the :class:`Scene` that :func:`~.loader.load_scene` reads from
``scene.toml``, and what it answers about its place graph, its people and its start.

Everything here is a frozen value; the simulator builds SAPIEN bodies from it, the user
simulator plans walks on its graph, and perception names places with it. No sapien here.
The parts it is made of are in :mod:`.model`, its geometry queries in :mod:`.aiming`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from datetime import datetime
from functools import cached_property
from types import MappingProxyType

import networkx as nx

from ..core.geometry import Pose, yaw_quat
from ..core.world import WorldState
from .aiming import Aiming
from .model import (
    Avatar,
    Camera,
    Colour,
    Figure,
    Kind,
    Lights,
    Limb,
    Part,
    PerceptionParams,
    Person,
    PersonFacts,
    PhysicsParams,
    Place,
    Placed,
    RobotSpec,
    Room,
    Start,
    Wall,
    top_under,
)
from .people import LYING_ABOVE, figure, lying_rotation


@dataclass(frozen=True)
class Scene(Aiming):
    """The whole house; build it with :func:`~.loader.load_scene`."""

    name: str
    source: str
    size: tuple[float, float]
    wall_height: float
    wall_thickness: float
    floor_colour: Colour
    wall_colour: Colour
    rooms: tuple[Room, ...]
    walls: tuple[Wall, ...]
    kinds: Mapping[str, Kind]
    furniture: Mapping[str, Placed]
    objects: Mapping[str, Placed]
    places: Mapping[str, Place]
    edges: tuple[tuple[str, str, float], ...]
    cameras: Mapping[str, Camera]
    people: Mapping[str, Person]
    avatar: Avatar
    robot: RobotSpec
    start: Mapping[str, Start]
    perception: PerceptionParams
    lights: Lights
    physics: PhysicsParams
    clock: datetime | None = None
    """The date and time when the scene starts (the robot's clock reads it plus the session's
    time); None: the robot has no clock."""
    quiz: tuple[tuple[str, str], ...] = ()
    """(question, answer) pairs the robot knows: the competition's published quiz list."""
    scripts: tuple[str, ...] = ()
    """The Schank scripts the scene uses, by name (scripts_cd/NAME.cd), in order: a scene
    names its own, so an arena is never read with the kitchen's breakfast."""

    @cached_property
    def graph(self) -> nx.Graph:
        g = nx.Graph()
        for p in self.places.values():
            g.add_node(p.name, xy=p.xy)
        for a, b, length in self.edges:
            g.add_edge(a, b, length=length)
        return g

    def path(self, a: str, b: str) -> list[str]:
        """The shortest walk between two places, as place names."""
        return nx.shortest_path(self.graph, a, b, weight="length")

    def stop_of(self, furniture: str) -> Place:
        return next(p for p in self.places.values() if p.stop == furniture)


    def figure_parts(self, person: str) -> tuple[Part, Part]:
        """(head, body) of someone in the house who is not the user, in the frame on the
        floor under their head (where the start puts them, seated or standing)."""
        a, st = self.avatar, self.start[person]
        eye = self.people[person].eye_height - (a.seated_drop if st.seated else 0.0)
        d, h = a.body_size
        return (Part("sphere", (0.0, 0.0, eye), (2 * a.head_radius,) * 3, a.skin_colour),
                Part("cylinder", (-0.08, 0.0, eye - a.head_radius - 0.1 - h / 2), (d, d, h),
                     self.people[person].colour))

    def chest(self, person: str) -> tuple[float, float, float]:
        """Where one points at a person, in their figure's frame."""
        return self.figure(person).chest

    def _seat(self, person: str) -> Placed | None:
        """The seat, sofa or bed a sitting or lying person (with clothing) is on: the
        furniture whose stop they are at, when it has a top there."""
        st = self.start[person]
        if self.people[person].clothing is None or st.pose not in ("sitting", "lying"):
            return None
        return self.furniture.get(self.places[st.at].stop)

    def _seat_point(self, person: str) -> tuple[Placed, tuple[float, float, float]] | None:
        """(the furniture, the point of its top the person sits or lies on, in its frame)."""
        f = self._seat(person)
        if f is None:
            return None
        w, d, _ = f.kind.size
        x, y = (0.0, -0.05) if self.start[person].pose == "lying" else (0.0, min(0.0, -d / 2 + 0.3))
        if self.start[person].pose == "lying":
            length = self.people[person].eye_height + self.avatar.head_radius
            x, y = (-w / 2 + 0.08, y) if w >= d else (0.0, -d / 2 + 0.08)
            top = top_under(f, tuple(f.pose.transform((x + length / 2, y, 0.0) if w >= d
                                                      else (x, y + length / 2, 0.0))[:2]))
        else:
            top = top_under(f, tuple(f.pose.transform((x, y, 0.0))[:2]))
        return (f, (x, y, top)) if top is not None else None

    def figure(self, person: str) -> Figure:
        """How someone who is not the user is drawn: a person with clothing in its colour and
        garment, posed and gesturing as the start says; anyone else as the kitchen's (a head
        over a body)."""
        p, st = self.people[person], self.start[person]
        if p.clothing is None:
            head, body = self.figure_parts(person)
            return Figure((head, body), (), (body.centre[0], body.centre[1], body.centre[2] + body.size[2] / 4))
        seat = self._seat_point(person)
        height = seat[1][2] if seat is not None and st.pose == "sitting" else 0.45
        return figure(p.eye_height, self.avatar.head_radius, self.avatar.skin_colour, p.clothing,
                      st.pose or ("sitting" if st.seated else "standing"), st.gesture, height)

    def figure_pose(self, person: str) -> Pose:
        """Where a person's figure frame is at the start: sitting on their seat facing its
        front, lying on their bed along its length, else standing at their place."""
        seat = self._seat_point(person)
        if seat is None:
            return self.start_pose(person)
        f, (x, y, top) = seat
        if self.start[person].pose == "lying":
            w, d, _ = f.kind.size
            return f.pose * Pose.of((x, y, top + LYING_ABOVE), lying_rotation(w >= d))
        front = -f.pose.axis(1)
        return Pose.of((*f.pose.transform((x, y, 0.0))[:2], 0.0), yaw_quat(math.atan2(front[1], front[0])))

    def limb_pose(self, person: str, limb: Limb) -> Pose:
        """An arm's pivot in the world at the start."""
        return self.figure_pose(person) * limb.shoulder

    @cached_property
    def people_facts(self) -> Mapping[str, PersonFacts]:
        """Each person with clothing: where they are, pose, gesture and clothing, as the
        scene file says (the truth a GPSR answer is scored against)."""
        out = {}
        for name, st in self.start.items():
            p = self.people.get(name)
            if p is None or p.clothing is None:
                continue
            out[name] = PersonFacts(name, self.room_of.get(st.at, ""), st.at,
                                    st.pose or ("sitting" if st.seated else "standing"), st.gesture,
                                    p.clothing.colour, p.clothing.garment)
        return MappingProxyType(out)

    def start_pose(self, agent: str) -> Pose:
        """Where the start puts an agent: on the floor of its place, turned by its yaw."""
        st = self.start[agent]
        return Pose.of((*self.places[st.at].xy, 0.0), yaw_quat(st.yaw))

    @cached_property
    def room_of(self) -> Mapping[str, str]:
        """Furniture, place nodes and rooms -> the room they are in (a room is in itself)."""
        out = {p.name: p.room for p in self.places.values() if p.room}
        out.update({name: f.room for name, f in self.furniture.items()})
        out.update({r.name: r.name for r in self.rooms})
        return MappingProxyType(out)

    def initial_world(self) -> WorldState:
        """The start as a world state: objects on or in their furniture, agents at their
        places, every door shut (what the robot knows before it has looked)."""
        at = {name: p.support for name, p in self.objects.items() if p.support}
        at.update({agent: s.at for agent, s in self.start.items()})
        doors = frozenset(n for n, f in self.furniture.items() if f.kind.door is not None)
        return WorldState(at=MappingProxyType(at), room_of=self.room_of,
                          agents=frozenset(self.start), shut=doors, doors=doors)

    def entity_owner(self, entity: str) -> str:
        """The thing an entity of the simulation belongs to: ``fridge/door`` is the fridge."""
        return entity.split("/")[0]
