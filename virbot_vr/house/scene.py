"""The house as one value: the :class:`Scene` that :func:`~.loader.load_scene` reads from
``scene.toml``, and what it answers about its place graph, its people and its start.

Everything here is a frozen value; the simulator builds SAPIEN bodies from it, the user
simulator plans walks on its graph, and perception names places with it. No sapien here.
The parts it is made of are in :mod:`.model`, its geometry queries in :mod:`.aiming`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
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
    Kind,
    Lights,
    Part,
    PerceptionParams,
    Person,
    PhysicsParams,
    Place,
    Placed,
    RobotSpec,
    Room,
    Start,
    Wall,
)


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
        body = self.figure_parts(person)[1]
        return (body.centre[0], body.centre[1], body.centre[2] + body.size[2] / 4)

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
        return WorldState(at=MappingProxyType(at), room_of=self.room_of,
                          agents=frozenset(self.start))

    def entity_owner(self, entity: str) -> str:
        """The thing an entity of the simulation belongs to: ``fridge/door`` is the fridge."""
        return entity.split("/")[0]
