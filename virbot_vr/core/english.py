"""English number: plurals, singulars and "is" or "are", decided here and nowhere else.

The lexicon reads "the plates" as the plate by :func:`plural`; the GPSR loader lets "a
drink" name the drinks by :func:`singular`; every sentence the robot says about a thing
agrees with it by :func:`be`, in Python and in the planner's rules alike (the rules receive
each thing's number as a fact, made by :func:`is_plural`).
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Sequence
from enum import StrEnum
from typing import TYPE_CHECKING

from .cd import CD

if TYPE_CHECKING:
    from .world import WorldState


class Number(StrEnum):
    """A noun's grammatical number, as the planner's rules receive it."""

    SINGULAR = "singular"
    PLURAL = "plural"


def plural(phrase: str) -> str:
    """The regular English plural of a phrase's last word (knife -> knives, glass -> glasses)."""
    head, _, last = phrase.rpartition(" ")
    if last.endswith(("s", "sh", "ch", "x")):
        last += "es"
    elif last.endswith("fe"):
        last = last[:-2] + "ves"
    elif last.endswith("y") and last[-2:-1] not in "aeiou":
        last = last[:-1] + "ies"
    else:
        last += "s"
    return f"{head} {last}" if head else last


def is_plural(name: str) -> bool:
    """Whether a canonical name is a plural noun: the house's names are plural where the
    thing is (eggs, keys, drinks), and a word in -ss is singular (glass)."""
    last = name.replace("-", " ").rpartition(" ")[2]
    return len(last) > 1 and last.endswith("s") and not last.endswith("ss")


def number(name: str) -> Number:
    return Number.PLURAL if is_plural(name) else Number.SINGULAR


def singular(phrase: str) -> str:
    """The singular of a plural phrase ("drinks" -> "drink"); a singular phrase unchanged."""
    return phrase[:-1] if is_plural(phrase) else phrase


def be(name: str) -> str:
    """"is" or "are", agreeing with the thing: the eggs are, the glass is."""
    return "are" if is_plural(name) else "is"


def _plain(name: str) -> str:
    return f"the {name.replace('-', ' ')}"


def at_place(place: str, world: WorldState, spoken: Callable[[str], str] = _plain) -> str:
    """Where a thing is, with the preposition its place takes: "in the fridge" (a cabinet),
    "in the kitchen" (a room), "on the counter" (any other furniture)."""
    inside = place in world.doors or is_room(place, world)
    return f"{'in' if inside else 'on'} {spoken(place)}"


def is_room(place: str, world: WorldState) -> bool:
    """Whether a place is a room (rooms are in themselves; what furniture stands in is a room)."""
    return world.room_of.get(place) == place or place in set(world.room_of.values())


def whose(holder: str, listener: str | None, spoken: Callable[[str], str] = _plain) -> str:
    """A holder as the robot names them to ``listener``: "you", "I", "the mother"."""
    return "you" if holder == listener else "I" if holder == "robot" else spoken(holder)


def where_is(thing: str, world: WorldState, spoken: Callable[[str], str] = _plain,
             listener: str | None = None, kept: Sequence[str] = ()) -> str:
    """The answer to "where is X" from a world model, without a full stop: a question's
    answer and the planner's rules (which add one, as to all they say) both say this.
    ``spoken`` names things as the robot says them; ``listener`` is "you"; ``kept``, where
    the thing is kept (said of one the robot has not seen yet)."""
    place = world.where(thing)
    if place is None and thing in world.unseen and kept:
        where = _or([at_place(k, world, spoken) for k in kept[:3]])
        return f"I have not seen {spoken(thing)} yet; {'they are' if is_plural(thing) else 'it is'} usually {where}"
    if place is None:
        return f"I do not know where {spoken(thing)} {be(thing)}"
    room, held = world.room(thing), world.holder(thing)
    if held:
        who = whose(held, listener, spoken)
        return f"{who[0].upper()}{who[1:]} {'has' if who not in ('you', 'I') else 'have'} {spoken(thing)}"
    text = f"{spoken(thing)[0].upper()}{spoken(thing)[1:]} {be(thing)} {at_place(place, world, spoken)}"
    return text + (f" {at_place(room, world, spoken)}" if room and room != place else "")


def ago(seconds: float) -> str:
    """How long ago, said: "just now", "12 seconds ago", "3 minutes ago"."""
    if seconds < 2.0:
        return "just now"
    if seconds < 90.0:
        return f"{round(seconds)} seconds ago"
    return f"{round(seconds / 60.0)} minutes ago"


def act_said(cd: CD, world: WorldState, spoken: Callable[[str], str] = _plain, listener: str | None = None,
             gerund: bool = True) -> str | None:
    """An act as words, without its actor: "going to the dining table", "taking the milk",
    "pouring the milk into the glass", "bringing the cup to you" (gerund), or "went to the
    dining table" (past); None for an act the robot has no words for."""
    prim, obj, to = cd.primitive, cd.get("OBJECT"), cd.get("TO")
    actor = cd.get("ACTOR")

    def name(x: object) -> str:
        return whose(str(x), listener, spoken) if str(x) in world.agents else spoken(str(x))

    def verb(ing: str, past: str) -> str:
        return ing if gerund else past

    def known(x: object) -> bool:  # a name said, not a hand
        return isinstance(x, str) and x not in ("NIL", "?") and not x.endswith(("-hands", "-hand"))

    if prim == "PTRANS" and obj == actor and known(to):
        return f"{verb('going', 'went')} to {name(to)}"
    if prim == "PTRANS" and known(obj) and known(to):
        if str(to) in world.agents:
            return f"{verb('taking', 'took')} {name(obj)} to {name(to)}"
        if str(to) not in world.room_of:  # into a container object: poured
            return f"{verb('pouring', 'poured')} {name(obj)} into {name(to)}"
        return f"{verb('putting', 'put')} {name(obj)} {at_place(str(to), world, spoken)}"
    if prim == "ATRANS" and known(obj) and known(to):
        return f"{verb('bringing', 'brought')} {name(obj)} to {name(to)}"
    if prim == "GRASP" and known(obj):
        return f"{verb('taking', 'took')} {name(obj)}"
    if prim == "PROPEL" and known(obj):
        result = cd.get("RESULT")
        closed = isinstance(result, CD) and result.get("VALUE") == "closed"
        return f"{verb('closing', 'closed') if closed else verb('opening', 'opened')} {name(obj)}"
    if prim == "ATTEND" and known(to):
        by_hand = cd.get("OBJECT") == "hand"
        return f"{verb('pointing', 'pointed') if by_hand else verb('looking', 'looked')} at {name(to)}"
    if prim == "MOVE" and known(to):
        return f"{verb('reaching', 'reached')} for {name(to)}"
    if prim == "STOP":
        return verb("stopping", "stopped")
    if prim == "SPEAK" and isinstance(obj, CD) and obj.primitive == "ANSWER" and known(obj.get("OF")) \
            and obj.get("QUESTION") in ("contents", "door"):  # gone to look, to tell what is there
        of = str(obj.get("OF"))
        asked = f"what is {at_place(of, world, spoken)}" if obj.get("QUESTION") == "contents" \
            else f"whether {name(of)} {be(of)} open"
        return f"{verb('finding out', 'found out')} {asked}"
    return None


def places_said(places: Sequence[str], world: WorldState, cabinets: Collection[str],
                spoken: Callable[[str], str]) -> str:
    """Places in the order given, as a phrase, each room said once after its furniture: "on
    the nightstand in the bedroom and in the fridge and on the counter in the kitchen" (in
    a cabinet, on anything else; a preposition said again only where it changes)."""
    groups: list[tuple[str, list[str]]] = []
    for p in places:
        room = world.room(p) or ""
        if groups and groups[-1][0] == room:
            groups[-1][1].append(p)
        else:
            groups.append((room, [p]))
    said = []
    for room, items in groups:
        words, last = [], ""
        for p in items:
            prep = "in" if p in cabinets or p == room else "on"
            words.append((f"{prep} " if prep != last else "") + spoken(p))
            last = prep
        text = _and(words)
        said.append(text + (f" in {spoken(room)}" if room and room not in items else ""))
    return _and(said)


def _and(words: Sequence[str], conjunction: str = "and") -> str:
    """a, b and c."""
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + f" {conjunction} " + words[-1]


def _or(words: Sequence[str]) -> str:
    return _and(words, "or")


def sentence(text: str) -> str:
    """A message as the robot says it: its first letter capital, a full stop unless it ends
    in one ("breakfast is ready" -> "Breakfast is ready.")."""
    text = text.strip()
    if not text:
        return text
    text = text[0].upper() + text[1:]
    return text if text[-1] in ".!?" else text + "."


NUMBERS = ("no", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten",
           "eleven", "twelve", "thirteen", "fourteen", "fifteen", "sixteen", "seventeen", "eighteen",
           "nineteen", "twenty")
"""How many, in words (past twenty, the figure)."""


def counted(n: int, noun: str) -> str:
    """A count with its noun agreeing: "no plates", "one plate", "three plates" (a plural
    name such as "drinks" counts as its singular)."""
    one = singular(noun.replace("-", " "))
    word = NUMBERS[n] if 0 <= n < len(NUMBERS) else str(n)
    return f"{word} {one if n == 1 else plural(one)}"


GESTURES_SAID = {"waving": "waving", "raising-left-arm": "raising their left arm",
                 "raising-right-arm": "raising their right arm", "pointing-left": "pointing to the left",
                 "pointing-right": "pointing to the right"}
"""A gesture atom (docs/gpsr.md) as the robot says it."""


def person_said(n: int, pose: str = "", gesture: str = "", colour: str = "", garment: str = "") -> str:
    """People of a description, counted, without where: "one person", "two sitting people
    waving", "no people wearing a red shirt" (``n`` < 0: one, without the number: "person
    waving")."""
    pre = f"{pose} " if pose else ""
    noun = "person" if n == 1 or n < 0 else "people"
    head = (f"{NUMBERS[n] if n < len(NUMBERS) else n} " if n >= 0 else "") + pre + noun
    after = [GESTURES_SAID.get(gesture, gesture.replace("-", " "))] if gesture else []
    if colour or garment:
        clothes = " ".join(w for w in (colour, garment) if w)
        one = n in (1, -1)
        if garment and one:
            clothes = ("an " if clothes[0] in "aeiou" else "a ") + clothes
        elif garment:
            clothes = plural(clothes)
        after.append(f"wearing {clothes}")
    return " ".join([head, " and ".join(after)]) if after else head
