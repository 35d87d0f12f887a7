"""The referee's set-up: before a GPSR command is given, what it names is made true.

At a competition the referees arrange the arena for each command: the person to greet is
in the room the command names, doing what it says; the thing to fetch is on the placement;
and the day and hour are those of the episode (a date of 2026 and a time of day, drawn).
Here :func:`stage` reads the command's gold CDs (the generator's, never the robot's
reading) and says which people and objects an episode pins (:class:`Staging`); the seeded
draw fills the rest. The set-up is a best effort: a pose the place has no furniture for, a
placement with no room left, is drawn otherwise, and the scorer judges against what the
episode really holds, so a command about something absent expects the robot to say so.
"""

from __future__ import annotations

import math
import random
from collections.abc import Iterator
from datetime import datetime, timedelta

from ..core.arena import Arena
from ..core.cd import CD
from ..house.arena_scene import SITS_ON, PersonPin, Staging
from ..house.layout import Layout, LocationHint

DESCRIBED = ("NAME", "POSE", "GESTURE", "COLOUR", "GARMENT")
"""The slots of a (PERSON ...) description a pin copies."""
COUNTED = (0, 3)
"""How many fitting things or people a count question is staged with (either end may come)."""


def person_slots(person: CD) -> dict[str, str]:
    """A description's slots as atoms: ``(PERSON (GESTURE waving) (AT patio))`` ->
    ``{"GESTURE": "waving", "AT": "patio"}``."""
    return {name: str(value) for name, value in person.slots if isinstance(value, str) and value != "NIL"}


def people_named(cd: CD) -> Iterator[CD | str]:
    """Every person a CD names, nested slots included: descriptions and names alike (a name
    is a plain atom where a person goes: an ATRANS's TO, a guide's OBJECT, a follow's ACTOR)."""
    for _, value in cd.slots:
        if isinstance(value, CD):
            if value.primitive == "PERSON":
                yield value
            else:
                yield from people_named(value)


class _Stager:
    """One command's set-up, drawn with one random stream."""

    def __init__(self, arena: Arena, layout: Layout, rng: random.Random) -> None:
        self.rng = rng
        self.layout = layout
        self.locations = {loc.name: loc for loc in layout.locations}
        self.rooms = {r.name for r in layout.rooms}
        self.names = {w.name for w in arena.names}
        self.classes = {c.name for c in arena.classes}
        self.objects = {o.name: o.categories[0] for o in arena.objects}
        self.people: list[PersonPin] = []
        self.things: dict[str, str] = {}
        self.taken: set[str] = set()
        self.seen: set[str] = set()

    # ---------------------------------------------------------------- people
    def spot(self, at: str, pose: str | None) -> LocationHint | None:
        """A location for a person at ``at`` (a location, or a room: one of its locations with
        furniture for the pose), not taken by another pin."""
        if at in self.locations and self.locations[at].kind != "mark":
            return self.locations[at] if at not in self.taken else None
        if at in self.locations:  # an entrance, where the user waits: the nearest spot of its room
            mark = self.locations[at]
            near = sorted((loc for loc in self.layout.locations if loc.room == mark.room and loc.kind != "mark"
                           and loc.name not in self.taken), key=lambda loc: math.dist(loc.stop, mark.at))
            return near[0] if near else None
        spots = [loc for loc in self.layout.locations if loc.room == at and loc.kind != "mark"
                 and loc.name not in self.taken]
        fitting = [loc for loc in spots if loc.kind in SITS_ON.get(pose or "", ())]
        if pose == "standing" or pose is None:
            fitting = [loc for loc in spots if loc.kind not in ("seat", "sofa", "bed")]
        pool = fitting or spots
        return self.rng.choice(pool) if pool else None

    def pin_person(self, slots: dict[str, str], at: str | None, copies: int = 1) -> None:
        key = repr(sorted(slots.items())) + f"@{at}"
        if at is None or key in self.seen:
            return
        self.seen.add(key)
        for _ in range(copies):
            loc = self.spot(at, slots.get("POSE"))
            if loc is None:
                return
            name = slots.get("NAME")
            if name is not None and name in {p.name for p in self.people}:
                return
            self.taken.add(loc.name)
            self.people.append(PersonPin(loc.name, name, slots.get("POSE"), slots.get("GESTURE"),
                                         slots.get("COLOUR"), slots.get("GARMENT")))

    def person(self, who: object, at: str | None = None) -> None:
        """Pin someone a command names: a description at its AT (else ``at``), or a name."""
        if isinstance(who, CD):
            slots = person_slots(who)
            self.pin_person({k: v for k, v in slots.items() if k in DESCRIBED}, slots.get("AT") or at)
        elif isinstance(who, str) and who in self.names:
            self.pin_person({"NAME": who}, at)

    # ---------------------------------------------------------------- things
    def thing(self, what: str, placement: str | None, copies: int = 1) -> None:
        """Pin an object (or ``copies`` of a class) on a placement; a room: one of its placements."""
        if placement is None:
            return
        if placement in self.rooms:
            pool = [loc.name for loc in self.layout.locations if loc.room == placement and loc.placement]
            if not pool:
                return
            placement = self.rng.choice(pool)
        elif not (placement in self.locations and self.locations[placement].placement):
            return
        if what in self.objects:
            self.things.setdefault(what, placement)
            return
        members = sorted(o for o, c in self.objects.items() if (c == what or what == "object") and o not in self.things)
        for o in self.rng.sample(members, min(copies, len(members))):
            self.things[o] = placement

    # ---------------------------------------------------------------- the command
    def stage(self, cds: tuple[CD, ...]) -> Staging:
        here: str | None = None
        for cd in cds:
            p, obj, to, frm = cd.primitive, cd.get("OBJECT"), cd.get("TO"), cd.get("FROM")
            frm_s = frm if isinstance(frm, str) and frm != "NIL" else None
            instrument = cd.get("INSTRUMENT")
            if p == "PTRANS" and obj == "robot" and not isinstance(instrument, CD):
                here = str(to)
            elif p == "PTRANS" and isinstance(instrument, CD):  # follow
                self.person(instrument.get("ACTOR"), frm_s)
            elif p == "PTRANS" and obj != "robot" and (isinstance(obj, CD) or obj in self.names):  # guide
                self.person(obj, frm_s)
            elif p == "PTRANS" and isinstance(obj, str):  # place: the thing is what was taken
                continue
            elif p == "ATTEND" and isinstance(to, CD):
                self.person(to)
            elif p == "ATTEND" and isinstance(to, str):
                self.thing(to, here)
            elif p in ("GRASP", "ATRANS") and isinstance(obj, str) and frm_s:
                self.thing(obj, frm_s)
            elif p == "SPEAK" and isinstance(obj, CD) and obj.primitive == "ANSWER":
                self.answer(obj, here)
            for who in people_named(cd):
                self.person(who)
            if p == "ATRANS" and isinstance(to, str) and to in self.names:
                self.person(to, here)
        start = datetime(2026, 1, 1, 8) + timedelta(days=self.rng.randrange(365), minutes=self.rng.randrange(600))
        return Staging(tuple(self.people), tuple(sorted(self.things.items())), start.isoformat())

    def answer(self, answer: CD, here: str | None) -> None:
        """A question's set-up: things or people to count, things to compare, someone to describe."""
        question, of = answer.get("QUESTION"), answer.get("OF")
        if question == "count" and isinstance(of, CD):
            slots = person_slots(of)
            self.pin_person({k: v for k, v in slots.items() if k in DESCRIBED}, slots.get("AT"),
                            self.rng.randint(*COUNTED))
        elif question == "count" and isinstance(of, str):
            self.thing(of, here, self.rng.randint(*COUNTED))
        elif question in ("name", "pose", "gesture") and isinstance(of, CD):
            self.pin_person({}, person_slots(of).get("AT"))
        elif isinstance(of, str):  # biggest, lightest ...: a few to compare
            self.thing(of, here, self.rng.randint(2, 3))


def stage(cds: tuple[CD, ...], arena: Arena, layout: Layout, rng: random.Random) -> Staging:
    """What an episode pins for a command with these gold CDs (docs/gpsr.md's labels)."""
    return _Stager(arena, layout, rng).stage(cds)
