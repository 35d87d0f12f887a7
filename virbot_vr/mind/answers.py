"""Answers to questions, from the scripts (what people do, what must have happened) and the
world state (where things are, who holds them): what the robot says, the CD it rests on, and
on what (observed, inferred, world, script or unknown)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..core.cd import CD, NIL, match
from ..core.english import where_is
from ..core.world import WorldState

if TYPE_CHECKING:
    from .scripts import ScriptTracker


@dataclass(frozen=True)
class Answer:
    cd: CD | None
    text: str
    basis: str
    """observed, inferred, world, script or unknown: what the answer rests on."""


def answer(question: CD, tracker: ScriptTracker, world: WorldState | None) -> Answer:
    """Answer a question CD from the scripts (what people do, what must have happened) and
    the world state (where things are, who holds them)."""
    q = question
    if q.get("MODE") != "?" and any(v == NIL for _, v in q.slots):  # "where is it?" with nothing said before
        return Answer(None, "Which one do you mean? Please name it", "unknown")
    if q.primitive == "DOING":
        who = q.get("ACTOR")
        inst = tracker.active.get(who) if isinstance(who, str) else None
        if inst is None:
            return Answer(None, f"I do not know what the {who} is doing", "unknown")
        step = inst.last or NIL
        text = f"The {who} is {inst.script.title}: " + (
            inst.script.step(step).text if inst.last else "it has just begun")
        if inst.ended:
            text = f"The {who} has finished {inst.script.title}"
        return Answer(CD.of("DOING", actor=who, script=inst.script.name, step=step), text, "script")
    if world is not None and q.primitive == "LOC" and q.get("AT") == "?":
        thing = q.get("OBJECT")
        place = world.where(thing) if isinstance(thing, str) else None
        if not isinstance(thing, str) or place is None:
            return Answer(None, where_is(str(thing), world), "unknown")
        return Answer(CD.of("LOC", object=thing, at=place), where_is(thing, world), "world")
    if world is not None and q.primitive == "LOC" and q.get("OBJECT") == "?":
        at = q.get("AT")
        people = world.who_at(at) if isinstance(at, str) else ()
        text = f"In the {at}: " + (", ".join(f"the {w}" for w in people) if people else "nobody")
        # A CD holds one filler per slot: with several people there, it names the first (the text all).
        return Answer(CD.of("LOC", object=people[0], at=at) if people else None, text, "world")
    if world is not None and q.primitive == "POSSESS" and q.get("OBJECT") == "?":
        thing = q.get("VALUE")
        held = world.holder(thing) if isinstance(thing, str) else None
        if held:
            return Answer(CD.of("POSSESS", object=held, value=thing), f"The {held} has the {thing}", "world")
        place = world.where(thing) if isinstance(thing, str) else None
        text = f"Nobody has the {thing}" + (f"; it is at the {place}" if place else "")
        return Answer(None, text, "world")
    if q.get("MODE") == "?":
        return _yes_no(q, tracker)
    return Answer(None, "I cannot answer that", "unknown")


def _yes_no(q: CD, tracker: ScriptTracker) -> Answer:
    """Did it happen? Look through the steps of every actor's script, observed or inferred."""
    pattern = CD(q.primitive, tuple((n, v) for n, v in q.slots if n != "MODE"))
    actor = pattern.get("ACTOR")
    for inst in [*(i for _, i in sorted(tracker.active.items())), *reversed(tracker.finished)]:
        if isinstance(actor, str) and actor not in (NIL, inst.actor):
            continue
        for step in inst.script.steps:
            state = inst.state(step.name)
            if state.cd is not None and state.status != "pending" and match(pattern, state.cd) is not None:
                how = ("I saw it" if state.status == "observed"
                       else f"inferred: {inst.script.title} says so ({step.text})")
                return Answer(state.cd, f"Yes ({how})", state.status)
    return Answer(None, "I have no reason to think so", "unknown")
