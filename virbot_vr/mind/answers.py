"""Answers to questions: from the episodic memory (what the robot saw and did, and when),
the scripts (what people are doing, what must have happened) and the world state (where
things are, who holds them, which doors are open). What the robot says, the CD it rests on,
and on what (observed, did, inferred, world, script or unknown). Script wording never
reaches a reply: a script is named by its title.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..core.beliefs import How
from ..core.cd import CD, NIL, Quote, match
from ..core.english import act_said, ago, at_place, be, is_room, where_is, whose
from ..core.world import WorldState
from .memory import Episode, Memory, question_pattern

if TYPE_CHECKING:
    from .scripts import ScriptTracker


@dataclass(frozen=True)
class Answer:
    cd: CD | None
    text: str
    basis: str
    """observed, did, told, inferred, world, script or unknown: what the answer rests on."""
    goal: CD | None = None
    """What the robot will do to find out, when it does not know yet (go and look)."""


@dataclass(frozen=True)
class Asked:
    """Who asks, and what the robot knows to answer them."""

    tracker: ScriptTracker
    world: WorldState | None = None
    memory: Memory | None = None
    listener: str | None = None
    """Who asked: they are "you"."""
    now: float = 0.0

    def spoken(self, name: str) -> str:
        vocabulary = self.tracker.language.vocabulary
        return vocabulary[name].spoken if vocabulary.kind(name) is not None else f"the {name.replace('-', ' ')}"

    def kept(self, name: str) -> tuple[str, ...]:
        return self.tracker.language.vocabulary.kept_in(name)

    def named(self, name: str) -> str:
        """Someone in the middle of a sentence: "you" to the one asking, else their name."""
        return "you" if name == self.listener else self.spoken(name)

    def who(self, name: str) -> str:
        """A person or the robot as a sentence's subject: "You", "I", "The mother"."""
        w = whose(name, self.listener, self.spoken)
        return w[0].upper() + w[1:]


def answer(question: CD, tracker: ScriptTracker, world: WorldState | None, memory: Memory | None = None,
           listener: str | None = None, now: float = 0.0) -> Answer:
    """Answer a question CD, asked by ``listener`` at ``now``."""
    return _answer(question, Asked(tracker, world, memory, listener, now))


def _answer(q: CD, a: Asked) -> Answer:
    if q.get("MODE") != "?" and any(v == NIL for _, v in q.slots):  # "where is it?" with nothing said before
        return Answer(None, "Which one do you mean? Please name it", "unknown")
    world = a.world
    if q.primitive == "DOING":
        return _doing(q, a)
    if q.primitive == "ISA":
        shown = str(q.get("OBJECT"))
        return Answer(CD.of("ISA", object=shown, value=shown), f"It is {a.spoken(shown)}", "observed")
    if world is not None and q.primitive == "LOC" and q.get("AT") == "?" and q.get("TIME") == "past":
        return _where_was(str(q.get("OBJECT")), world, a)
    if world is not None and q.primitive == "LOC" and q.get("AT") == "?":
        thing = q.get("OBJECT")
        if isinstance(thing, str) and thing in world.agents and world.where(thing):
            place = str(world.where(thing))
            verb = "am" if thing == "robot" else "are" if thing == a.listener else "is"
            return Answer(CD.of("LOC", object=thing, at=place), f"{a.who(thing)} {verb} {_stands(place, world, a)}",
                          "world")
        if isinstance(thing, str) and thing in world.room_of and world.room_of[thing] != thing:  # furniture
            room = world.room_of[thing]
            return Answer(CD.of("LOC", object=thing, at=room),
                          f"{a.spoken(thing)[0].upper()}{a.spoken(thing)[1:]} {be(thing)} in {a.spoken(room)}", "world")
        found = world.where(thing) if isinstance(thing, str) else None
        said = where_is(str(thing), world, a.spoken, a.listener, a.kept(str(thing)))
        return Answer(CD.of("LOC", object=thing, at=found) if found else None, said, "world" if found else "unknown")
    if world is not None and q.primitive == "LOC" and q.get("OBJECT") == "?":
        return _what_at(str(q.get("AT")), world, a)
    if world is not None and q.primitive == "POSSESS" and q.get("VALUE") == "?":  # "what are you holding?"
        holding = str(q.get("OBJECT"))
        things = world.held_by(holding)
        verb = "am" if holding == "robot" else "are" if holding == a.listener else "is"
        return Answer(CD.of("POSSESS", object=holding, value=things[0]) if things else None,
                      f"{a.who(holding)} {verb} " + (f"holding {_and([a.spoken(x) for x in things])}" if things
                                                    else "holding nothing"), "world")
    if world is not None and q.primitive == "POSSESS" and q.get("MODE") == "?":  # "does the father have the keys?"
        who, thing = str(q.get("OBJECT")), str(q.get("VALUE"))
        holder = world.holder(thing)
        said = where_is(thing, world, a.spoken, a.listener, a.kept(thing))
        return Answer(CD.of("POSSESS", object=holder, value=thing) if holder else None,
                      f"{'Yes' if holder == who else 'No'}: {_within(said)}", "world")
    if world is not None and q.primitive == "POSSESS" and q.get("OBJECT") == "?":
        value = q.get("VALUE")
        thing = value if isinstance(value, str) else str(value)
        held = world.holder(thing)
        if held:
            verb = "have" if held in ("robot", a.listener) else "has"
            return Answer(CD.of("POSSESS", object=held, value=thing), f"{a.who(held)} {verb} {a.spoken(thing)}",
                          "world")
        lies = world.where(thing)
        text = f"Nobody has {a.spoken(thing)}" + (f"; it is {_at(lies, world, a.spoken)}" if lies else "")
        return Answer(None, text, "world")
    if world is not None and q.get("TIME") == "past" and q.primitive in ("LOC", "STATE"):
        return _was(q, world, a)
    if world is not None and q.primitive == "LOC" and q.get("MODE") == "?":
        return _is_at(str(q.get("OBJECT")), str(q.get("AT")), world, a)
    if world is not None and q.primitive == "STATE" and q.get("MODE") == "?":
        return _door(q, world, a)
    asked = next((s for s in ("OBJECT", "TO") if q.get(s) == "?"), None)
    if q.get("MODE") == "?" and asked is not None:
        return _what_was(q, asked, a)
    if q.get("MODE") == "?":
        return _yes_no(q, a)
    return Answer(None, "I cannot answer that", "unknown")


def _at(place: str, world: WorldState, spoken: Callable[[str], str]) -> str:
    """"on the counter in the kitchen": the place and, when it is furniture, its room."""
    room = world.room(place)
    return at_place(place, world, spoken) + (f" {at_place(room, world, spoken)}" if room and room != place else "")


def _stands(node: str, world: WorldState, a: Asked) -> str:
    """Where a person or the robot stands: "in the kitchen", "at the sofa in the living room"."""
    if is_room(node, world):
        return f"in {a.spoken(node)}"
    room = world.room(node)
    return f"at {a.spoken(node)}" + (f" in {a.spoken(room)}" if room and room != node else "")


def _doing(q: CD, a: Asked) -> Answer:
    who = str(q.get("ACTOR"))
    world = a.world or WorldState()
    if who == "robot" and a.memory is not None:
        goal = a.memory.goal
        doing = act_said(goal, world, a.spoken, a.listener) if goal is not None else None
        if goal is None:
            return Answer(CD.of("DOING", actor="robot", script=NIL, step=NIL),
                          "I am not doing anything right now", "did")
        return Answer(CD.of("DOING", actor="robot", script=NIL, step=NIL),
                      f"I am {doing}" if doing else "I am working on what I was asked", "did")
    inst = a.tracker.active.get(who)
    last = a.memory.last_act(who) if a.memory is not None else None
    seen = act_said(last.cd, world, a.spoken, a.listener) if last is not None else None
    subject = a.named(who)
    saw = f"I saw {subject} {seen} {ago(a.now - last.t)}" if last is not None and seen else ""
    if inst is None:
        if saw:
            return Answer(last.cd if last else None, saw, "observed")
        told = next((ep for ep in reversed(a.memory.episodes) if ep.how == How.TOLD and ep.cd.get("ACTOR") == who
                     and ep.t < a.now), None) if a.memory is not None else None
        words = told.cd.get("OBJECT") if told is not None else None
        if told is not None and isinstance(words, Quote):
            return Answer(told.cd, f"I do not know; {subject} last spoke to me {ago(a.now - told.t)}: "
                                   f"\"{words.text}\"", "told")
        return Answer(None, f"I do not know what {a.spoken(who)} is doing", "unknown")
    text = (f"{a.who(who)} has finished {inst.script.title}" if inst.ended
            else f"{a.who(who)} {'are' if who == a.listener else 'is'} {inst.script.title}")
    return Answer(CD.of("DOING", actor=who, script=inst.script.name, step=inst.last or NIL),
                  text + (f"; {saw}" if saw else ""), "script")


def _what_at(place: str, world: WorldState, a: Asked) -> Answer:
    """What is on or in a piece of furniture; who is in a room or at a place."""
    if place not in world.room_of:
        return Answer(None, "Where do you mean? Please name the place", "unknown")
    things = sorted(x for x, p in world.at.items() if p == place and x not in world.agents)
    people = [p for p in world.who_at(place) if p != "robot"]
    if is_room(place, world):  # a room: its people
        names = [a.spoken(p) for p in people]
        text = f"In {a.spoken(place)}: " + (_and(names) if names else "nobody")
        return Answer(CD.of("LOC", object=people[0], at=place) if people else None, text, "world")
    names = [a.spoken(x) for x in things] + [a.spoken(p) for p in people]
    where = at_place(place, world, a.spoken)
    if not names:
        room = world.room(place)
        if room is not None and room not in _rooms_been(world, a):
            return Answer(None, f"I have not been in {a.spoken(room)} yet; I will go and look", "unknown",
                          _find_out("contents", place, a))
        shut = place in world.doors and place not in world.open
        return Answer(None, f"I know of nothing {where}" + ("; its door is shut" if shut else ""), "world")
    first = things[0] if things else people[0]
    return Answer(CD.of("LOC", object=first, at=place), f"{where[0].upper()}{where[1:]}: {_and(names)}", "world")


def _find_out(question: str, of: str, a: Asked) -> CD:
    """The goal of going to see and telling the one who asked."""
    return CD.of("SPEAK", actor="robot", object=CD.of("ANSWER", question=question, of=of), to=a.listener or "user")


def _rooms_been(world: WorldState, a: Asked) -> set[str]:
    """The rooms the robot is in or has gone through (its own moves in the memory)."""
    nodes = {world.at.get("robot", "")}
    if a.memory is not None:
        nodes |= {str(ep.cd.get("TO")) for ep in a.memory.episodes
                  if ep.how == How.DONE and ep.cd.primitive == "PTRANS" and ep.cd.get("OBJECT") == "robot"}
    return {r for n in nodes if n and (r := world.room(n)) is not None}


def _is_at(thing: str, place: str, world: WorldState, a: Asked) -> Answer:
    """"Is the milk in the fridge?": yes when it is there or in that room."""
    where = world.where(thing)
    if where is None:
        return Answer(None, where_is(thing, world, a.spoken, a.listener, a.kept(thing)), "unknown")
    there = where == place or world.room(thing) == place
    said = where_is(thing, world, a.spoken, a.listener) if thing not in world.agents else \
        f"{a.who(thing)} {'am' if thing == 'robot' else 'is'} {_stands(where, world, a)}"
    return Answer(CD.of("LOC", object=thing, at=where), f"{'Yes' if there else 'No'}: {_within(said)}", "world")


def _within(sentence: str) -> str:
    """A sentence said after a colon or semicolon: its first letter small, but "I"."""
    return sentence if sentence.startswith("I ") else sentence[:1].lower() + sentence[1:]


def _was(q: CD, world: WorldState, a: Asked) -> Answer:
    """"Was the fridge open?", "was the milk in the fridge?": yes when an act the robot knows
    of left it so (someone opened the fridge, took the milk out of it or put it there), or it
    is so now; otherwise no when the robot would have seen it, else it does not know."""
    thing = str(q.get("OBJECT"))
    if q.primitive == "STATE":
        value = str(q.get("VALUE"))
        acts = [CD.of("PROPEL", object=thing, result=CD.of("STATE", object=thing, value=value))]
        other = "closed" if value == "open" else "open"
        undone = _recalled(CD.of("PROPEL", object=thing, result=CD.of("STATE", object=thing, value=other)), a)
        if undone is not None and undone.basis != "inferred" and _recalled(acts[0], a) is None:
            return Answer(undone.cd, f"Yes, until {undone.text}", undone.basis)  # opened: it was shut before
    else:
        place = str(q.get("AT"))
        acts = [CD.of(p, object=thing, **{end: place}) for p in ("PTRANS", "GRASP", "ATRANS")
                for end in ("from_", "to")]
        acts += [CD.of("PTRANS", actor=thing, object=thing, to=place)]  # a person who went there
    known = [k for cd in acts if (k := _recalled(cd, a)) is not None and k.basis != "inferred"]
    if known:
        latest = max(known, key=lambda k: _when(k, a))
        return Answer(latest.cd, f"Yes, {latest.text}", latest.basis)
    # No act known: how things are now.
    if q.primitive == "STATE":
        value = str(q.get("VALUE"))
        if thing not in world.open and thing not in world.shut:  # no door, or not seen: as the present asks
            return _door(CD.of("STATE", object=thing, value=value, mode="?"), world, a)
        state = "open" if thing in world.open else "closed"
        now, cd = f"{a.spoken(thing)} {be(thing)} {state}", CD.of("STATE", object=thing, value=state)
        if state == value:
            return Answer(cd, f"Yes, and it still is: {now}", "world")
        if a.memory is not None and a.memory.episodes:  # the robot was watching: it would have seen it
            return Answer(cd, f"No, I did not see {a.spoken(thing)} {value}; {now}", "world")
        return Answer(cd, f"I do not know; {now}", "unknown")
    where = world.where(thing)
    said = where_is(thing, world, a.spoken, a.listener, a.kept(thing))
    if where is None:
        return Answer(None, said, "unknown")
    cd = CD.of("LOC", object=thing, at=where)
    if where == place or world.room(thing) == place:
        return Answer(cd, f"Yes, and it still is: {_within(said)}", "world")
    return Answer(cd, f"I do not know; {_within(said)}", "unknown")


def _where_was(thing: str, world: WorldState, a: Asked) -> Answer:
    """"Where was the newspaper before?": where the latest move of it the robot knows of took
    it from (a place, not a hand), and how it knows; else where it is now."""
    moves = [ep for ep in reversed(a.memory.episodes) if ep.cd.primitive in ("PTRANS", "GRASP", "ATRANS")
             and ep.cd.get("OBJECT") == thing and isinstance(ep.cd.get("FROM"), str)
             and (ep.cd.get("FROM") in world.room_of or ep.cd.get("FROM") in world.doors)] if a.memory else []
    if not moves:
        now = _answer(CD.of("LOC", object=thing, at="?"), a)
        return Answer(now.cd, f"As far as I know it has not moved: {_within(now.text)}"
                      if now.cd is not None else now.text, now.basis)
    place = str(moves[0].cd.get("FROM"))
    how = _recalled(moves[0].cd, a)
    said = f"{a.spoken(thing)[0].upper()}{a.spoken(thing)[1:]} {'were' if be(thing) == 'are' else 'was'} " \
           f"{_at(place, world, a.spoken)}"
    return Answer(CD.of("LOC", object=thing, at=place), f"{said}; {how.text}" if how else said,
                  how.basis if how else "observed")


def _when(k: Answer, a: Asked) -> float:
    """When the act of a recalled answer happened (the memory's latest match)."""
    found = a.memory.find(k.cd) if a.memory is not None and k.cd is not None else None
    return found.t if found is not None else float("-inf")


def _and(words: list[str]) -> str:
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " and " + words[-1]


def _door(q: CD, world: WorldState, a: Asked) -> Answer:
    thing = str(q.get("OBJECT"))
    asked_open = q.get("VALUE") != "closed"
    if thing not in world.doors:
        return Answer(None, f"{a.spoken(thing)[0].upper()}{a.spoken(thing)[1:]} has no door", "world")
    if thing not in world.open and thing not in world.shut:
        room = world.room(thing)
        if room is not None and room not in _rooms_been(world, a):
            return Answer(None, f"I have not been in {a.spoken(room)} yet; I will go and see", "unknown",
                          _find_out("door", thing, a))
        return Answer(None, f"I have not seen {a.spoken(thing)} lately; I will go and see", "unknown",
                      _find_out("door", thing, a))
    is_open = thing in world.open
    state = "open" if is_open else "closed"
    yes = "Yes" if is_open == asked_open else "No"
    return Answer(CD.of("STATE", object=thing, value=state), f"{yes}, {a.spoken(thing)} {be(thing)} {state}", "world")




def _said(pattern: CD, a: Asked) -> Episode | None:
    """"Did the father ask for the newspaper?": the latest thing the actor told the robot that
    names everything the question's words name."""
    assert a.memory is not None
    language = a.tracker.language
    asked = pattern.get("OBJECT")
    named = language.names(asked.text) if isinstance(asked, Quote) else set()
    for ep in reversed(a.memory.episodes):
        if ep.how == How.TOLD and ep.cd.get("ACTOR") == pattern.get("ACTOR"):
            said = ep.cd.get("OBJECT")
            if isinstance(said, Quote) and ep.t < a.now and named <= language.names(said.text):
                return ep
    return None


def _what_was(q: CD, slot: str, a: Asked) -> Answer:
    """"What did the mother take out of the fridge?": the thing (or place) of the latest act
    the question describes, and how the robot knows it."""
    world = a.world or WorldState()
    known = _recalled(question_pattern(q), a)
    if known is None:
        no = _not_known(question_pattern(q), a)
        return Answer(None, "I did not see that" if no.basis in ("observed", "did") else no.text, no.basis)
    value = known.cd.get(slot) if known.cd is not None else None
    if not isinstance(value, str) or value == NIL:
        return Answer(None, "I do not know", "unknown")
    name = _at(value, world, a.spoken) if slot == "TO" and value in world.room_of else a.spoken(value)
    return Answer(known.cd, f"{name[0].upper()}{name[1:]}: {known.text}", known.basis)


def _yes_no(q: CD, a: Asked) -> Answer:
    """Did it happen? What the robot saw or did first, then what a script says must have."""
    pattern = question_pattern(q)
    known = _recalled(pattern, a)
    return Answer(known.cd, f"Yes, {known.text}", known.basis) if known is not None else _not_known(pattern, a)


def _recalled(pattern: CD, a: Asked) -> Answer | None:
    """The act a question describes as the robot knows it, and how, said after a "Yes, "
    ("I saw the mother opening the fridge 53 seconds ago"): what it saw, did or was told,
    then what a script says must have happened; None when nothing says it happened."""
    actor = pattern.get("ACTOR")
    world = a.world or WorldState()
    if a.memory is not None:
        found = _said(pattern, a) if pattern.primitive == "SPEAK" else a.memory.find(pattern)
        if found is not None:
            cd, how, t = found.cd, found.how, found.t
            when = ago(a.now - t)
            actor = actor if isinstance(actor, str) and actor != NIL else cd.get("ACTOR")  # "was the milk taken?"
            if how == How.TOLD:
                return Answer(cd, f"{a.named(str(actor))} told me {when}", "told")
            if how == How.DONE:
                done = act_said(cd, world, a.spoken, a.listener, gerund=False)
                return Answer(cd, f"I {done} {when}" if done else f"I did, {when}", "did")
            seen = act_said(cd, world, a.spoken, a.listener)
            return Answer(cd, f"I saw {a.named(str(actor))} {seen} {when}" if seen else f"I saw it {when}",
                          "observed")
    tracker = a.tracker
    for inst in [*(i for _, i in sorted(tracker.active.items())), *reversed(tracker.finished)]:
        if isinstance(actor, str) and actor not in (NIL, inst.actor):
            continue
        for step in inst.script.steps:
            state = inst.state(step.name)
            if state.cd is not None and state.status != "pending" and match(pattern, state.cd) is not None:
                if state.status == "observed":
                    return Answer(state.cd, "I saw it", "observed")
                return Answer(state.cd, f"I think so: it is part of {inst.script.title}, though I did not see it",
                              "inferred")
    return None


def _not_known(pattern: CD, a: Asked) -> Answer:
    """Nothing says the act happened: no when the robot would know (its own acts, what was
    said to it, what a tracked person did), else no reason to think so."""
    actor = pattern.get("ACTOR")
    if a.memory is not None and pattern.primitive == "SPEAK":  # the robot hears all that is said to it
        return Answer(None, f"No, I did not hear {a.named(str(actor))} say that", "told")
    if a.memory is not None and isinstance(actor, str) and a.memory.sees(actor):
        if actor == "robot":
            return Answer(None, "No, I did not", "did")
        return Answer(None, f"No, I did not see {a.named(actor)} do that", "observed")
    return Answer(None, "I have no reason to think so", "unknown")
