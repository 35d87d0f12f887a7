"""What the robot believes: where it last saw each thing, when, and how it came to know.

The simulation is the truth the body acts in; the planner, the rules, fusion and the
scripts read this instead. A belief comes from the robot's own camera (``seen``), from what
it did itself (``done``: it holds the thing, it put it down, it handed it over) or from the
VR system watching the user act on a thing (``perceived``). What the user says about a place
("bring the milk from the fridge") is not stored here: the goal's FROM slot carries it, and
the planner's rules search there first. A value: every update returns a new one.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from enum import StrEnum
from types import MappingProxyType

from .world import Appearance, WorldState


class How(StrEnum):
    """How the robot knows something: a belief, or an act it remembers."""

    SEEN = "seen"
    """In the line of sight of the robot's camera."""
    DONE = "done"
    """The robot's own act: held, put down or handed over."""
    PERCEIVED = "perceived"
    """The VR system saw the user take, move or use it."""
    TOLD = "told"
    """Someone said it to the robot (a command, a question, a statement)."""


@dataclass(frozen=True)
class Sighting:
    """One belief: a thing at a place (or a door open or closed), since when, and why."""

    place: str
    """A furniture item, a room, or an agent holding the thing ("open"/"closed" for a door)."""
    t: float
    """Simulation time the fact was last confirmed, seconds."""
    how: How


@dataclass(frozen=True)
class Beliefs:
    """The robot's world model: only what its sensors (and the VR system) told it."""

    at: Mapping[str, Sighting] = field(default_factory=lambda: MappingProxyType({}))
    """Thing -> where it was last seen."""
    doors: Mapping[str, Sighting] = field(default_factory=lambda: MappingProxyType({}))
    """Cabinet -> its door, "open" or "closed", as last seen."""
    people: Mapping[str, tuple[Appearance, float]] = field(default_factory=lambda: MappingProxyType({}))
    """Person -> how they looked when the camera last saw them, and when (seconds). Where
    people are is the VR system's (it tracks them); what they look like only the camera tells."""

    def saw(self, thing: str, place: str, t: float, how: How = How.SEEN) -> Beliefs:
        return replace(self, at=MappingProxyType({**self.at, thing: Sighting(place, t, how)}))

    def forget(self, thing: str) -> Beliefs:
        """Looked where it was believed and it is not there: its place is unknown again."""
        if thing not in self.at:
            return self
        return replace(self, at=MappingProxyType({k: v for k, v in self.at.items() if k != thing}))

    def door(self, cabinet: str, is_open: bool, t: float) -> Beliefs:
        state = Sighting("open" if is_open else "closed", t, How.SEEN)
        return replace(self, doors=MappingProxyType({**self.doors, cabinet: state}))

    def looked(self, person: str, appearance: Appearance, t: float) -> Beliefs:
        """The camera saw ``person`` looking so."""
        return replace(self, people=MappingProxyType({**self.people, person: (appearance, t)}))

    def where(self, thing: str) -> str | None:
        s = self.at.get(thing)
        return s.place if s else None

    def world(self, room_of: Mapping[str, str], agents: Mapping[str, str], things: Iterable[str],
              doors: frozenset[str] = frozenset()) -> WorldState:
        """As a :class:`WorldState` for the planner and the interface: the believed places,
        ``agents`` (name -> where they stand) as given, and each of ``things`` (what the
        house holds) believed nowhere listed as unseen, so a command may still name it;
        ``doors``, the furniture that has one."""
        at = {k: v.place for k, v in self.at.items()}
        at.update(agents)
        opened = frozenset(k for k, v in self.doors.items() if v.place == "open")
        shut = frozenset(k for k, v in self.doors.items() if v.place == "closed")
        return WorldState(at=MappingProxyType(at), room_of=room_of, agents=frozenset(agents), open=opened,
                          shut=shut, doors=doors,
                          unseen=frozenset(t for t in things if t not in at),
                          looks=MappingProxyType({p: a for p, (a, _) in sorted(self.people.items())}))
