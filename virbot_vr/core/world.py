"""What the house is like now: where each thing is, who holds what, which doors are open.

A value, updated by completed CDs (percepts of the simulation, or the robot's acts as the
simulation shows them), and printed in the paper's CD state forms:
``(LOC (OBJECT newspaper) (AT coffee-table))``, ``(POSSESS (OBJECT father) (VALUE newspaper))``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from types import MappingProxyType

from .cd import CD, NIL


def _frozen(d: Mapping[str, str]) -> Mapping[str, str]:
    return MappingProxyType(dict(d))


def resolve(name: str, table: Mapping[str, str], at: Mapping[str, str]) -> str | None:
    """``table``'s entry for ``name``, or else for where it is, following what holds or
    contains it (the milk in the fridge, the keys in the father's hand); None when the trail
    ends outside the table. The one way a thing's place is worked out: its room
    (:meth:`WorldState.room`), and the place node the robot goes to for it (the planner's
    rules ask Python, whose table is each furniture item's stop). A furniture item the model
    has somewhere (a chair the robot pushed into another room) is where it was put, not where
    the table has it."""
    seen: set[str] = set()
    while name not in table or name in at:
        if name in seen or name not in at:
            return None
        seen.add(name)
        name = at[name]
    return table[name]


@dataclass(frozen=True)
class Appearance:
    """How the robot saw a person look: the atoms of docs/gpsr.md, "" where there is none
    (no gesture; the kitchen's people wear no described clothing)."""

    pose: str
    gesture: str = ""
    colour: str = ""
    garment: str = ""


@dataclass(frozen=True)
class WorldState:
    at: Mapping[str, str] = field(default_factory=dict)
    """Thing or agent -> the furniture, room or agent it is at (an agent's name: held)."""
    room_of: Mapping[str, str] = field(default_factory=dict)
    """Furniture -> the room it stands in (rooms map to themselves)."""
    agents: frozenset[str] = frozenset()
    """People and the robot: what they are 'at' is where they stand; things 'at' them are held."""
    open: frozenset[str] = frozenset()
    """Furniture whose door is open."""
    shut: frozenset[str] = frozenset()
    """Furniture whose door is believed shut (neither here nor in ``open``: not known)."""
    doors: frozenset[str] = frozenset()
    """Furniture that has a door at all (a cabinet: things are in it, not on it)."""
    unseen: frozenset[str] = frozenset()
    """Things of the house the model has nowhere: the robot has not seen them yet (it knows
    the household owns them, not where they are; it searches for them)."""
    looks: Mapping[str, Appearance] = field(default_factory=dict)
    """Person -> how the robot last saw them (pose, gesture, clothing): only people it has
    seen; what a description ("the waving person") is matched against."""

    def exists(self, thing: str) -> bool:
        """Somewhere in the house: placed by the model, or owned and not seen yet."""
        return thing in self.at or thing in self.unseen

    def where(self, thing: str) -> str | None:
        return self.at.get(thing)

    def holder(self, thing: str) -> str | None:
        place = self.at.get(thing)
        return place if place in self.agents else None

    def held_by(self, agent: str) -> tuple[str, ...]:
        return tuple(sorted(t for t, p in self.at.items() if p == agent))

    def room(self, thing: str) -> str | None:
        """The room a thing is in (a room is in itself), following holders and containers."""
        return resolve(thing, self.room_of, self.at)

    def place_node(self, thing: str, nodes: Mapping[str, str]) -> str | None:
        """The place node where ``thing`` is reached, by ``nodes`` (furniture, rooms and
        nodes -> the node the robot stops at), following holders and containers."""
        return resolve(thing, nodes, self.at)

    def who_at(self, place: str) -> tuple[str, ...]:
        """Agents standing at a place or in a room."""
        return tuple(sorted(a for a in self.agents if self.at.get(a) == place or self.room(a) == place))

    def moved(self, thing: str, to: str) -> WorldState:
        return replace(self, at=_frozen({**self.at, thing: to}), unseen=self.unseen - {thing})

    def apply(self, cd: CD) -> WorldState:
        """The state after a completed act (slots still NIL change nothing)."""
        actor, obj, to = cd.get("ACTOR"), cd.get("OBJECT"), cd.get("TO")
        if not (isinstance(actor, str) and isinstance(obj, str) and isinstance(to, str)):
            return self
        if cd.primitive == "GRASP" and obj != NIL and actor != NIL:
            return self.moved(obj, actor)
        if cd.primitive in ("PTRANS", "ATRANS") and obj != NIL and to != NIL:
            return self.moved(obj, to)
        if cd.primitive == "PROPEL" and obj in self.room_of:
            result = cd.get("RESULT")
            if isinstance(result, CD) and result.get("VALUE") == "closed":
                return replace(self, open=self.open - {obj}, shut=self.shut | {obj})
            return replace(self, open=self.open | {obj}, shut=self.shut - {obj})
        return self

    def facts(self) -> list[CD]:
        """The state in CD form, sorted: LOC of every thing, POSSESS of every held thing."""
        out = []
        for thing in sorted(self.at):
            holder = self.holder(thing)
            if holder:
                out.append(CD.of("POSSESS", object=holder, value=thing))
            else:
                out.append(CD.of("LOC", object=thing, at=self.at[thing]))
        return out
