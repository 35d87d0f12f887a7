"""RoboCup@Home-style GPSR commands with their gold CDs, in an arena's own words.

The language benchmark's dev commands and the scored GPSR run's commands (:mod:`.run`) both
come from here. It is written from the rulebook's list of command kinds and labels every
command the way docs/gpsr.md says, independently of the reader it scores: it never imports
the language, mind or app layers (an import contract says so). Every label is built as text
and read back with :func:`virbot_vr.core.cd.parse_all`, so each one is a CD the evaluator can
read.

    python benchmarks/gpsr_generator.py ARENA_FOLDER [--seed N] [--count N] [--out FILE]
"""

from __future__ import annotations

import argparse
import random
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path

from ..core.arena import PLACEMENT, Arena, Word, read_arena
from ..core.cd import CD, parse_all


@dataclass(frozen=True)
class Item:
    """One generated command, its gold CDs in order, and its kind (clause kinds joined by +)."""

    command: str
    cds: tuple[CD, ...]
    kind: str


@dataclass(frozen=True)
class _Clause:
    """A clause's words, the CDs (as text) it means, and its kind."""

    text: str
    cds: tuple[str, ...]
    kind: str


@dataclass(frozen=True)
class _Thing:
    """An object as a clause names it: a listed object ("the apple") or a class in the
    singular ("a drink"), with the pronoun a later clause uses for it."""

    atom: str
    said: str
    pronoun: str
    source: str | None = None
    """The placement it was taken from: a later clause puts it somewhere else."""


# ------------------------------------------------------------------ rulebook words (docs/gpsr.md)

_Phrases = tuple[tuple[str, ...], tuple[str, ...]]
GESTURES: dict[str, _Phrases] = {
    # atom: (one person, after "the"/"a"; several people, for counting)
    "waving": (("waving person", "person waving", "person who is waving"),
               ("waving persons", "people waving", "waving people")),
    **{f"raising-{side}-arm": ((f"person raising their {side} arm", f"person who is raising their {side} arm",
                                f"person raising the {side} arm"),
                               (f"people raising their {side} arm", f"persons raising their {side} arm"))
       for side in ("left", "right")},
    **{f"pointing-{side}": ((f"person pointing to the {side}", f"person pointing {side}",
                             f"person who is pointing to the {side}"),
                            (f"people pointing to the {side}", f"persons pointing to the {side}",
                             f"people pointing {side}"))
       for side in ("left", "right")},
}
POSES: dict[str, _Phrases] = {
    "sitting": (("sitting person", "person sitting down", "person who is sitting"),
                ("sitting persons", "people sitting down", "sitting people", "persons sitting")),
    "standing": (("standing person", "person standing up", "person who is standing"),
                 ("standing persons", "people standing", "standing people")),
    "lying": (("person lying down", "lying person", "person who is lying down"),
              ("people lying down", "persons lying down", "lying persons")),
}
COLOURS: dict[str, tuple[str, ...]] = {
    "blue": ("blue",), "yellow": ("yellow",), "black": ("black",), "white": ("white",), "red": ("red",),
    "orange": ("orange",), "gray": ("gray", "grey"), "green": ("green",), "brown": ("brown",),
    "pink": ("pink",), "purple": ("purple",),
}
GARMENTS: dict[str, tuple[str, str]] = {
    "t-shirt": ("t-shirt", "t-shirts"), "shirt": ("shirt", "shirts"), "blouse": ("blouse", "blouses"),
    "sweater": ("sweater", "sweaters"), "coat": ("coat", "coats"), "jacket": ("jacket", "jackets"),
}
PERSON_INFO = ("name", "pose", "gesture")
COMPARISONS = ("biggest", "largest", "smallest", "heaviest", "lightest", "thinnest")
TALK: dict[str, _Phrases] = {
    # atom: (said as "tell/say X to them"; said as "tell them X")
    "about-yourself": (("something about yourself",), ("something about yourself",)),
    "time": (("the time",), ("the time", "what time it is")),
    "today": ((), ("what day is today", "what day it is today")),
    "tomorrow": ((), ("what day is tomorrow", "what day it is tomorrow")),
    "team-name": (("your team's name", "the name of your team"), ("your team's name", "the name of your team")),
    "team-country": (("your team's country", "the country of your team"),
                     ("your team's country", "which country your team is from")),
    "team-affiliation": (("your team's affiliation", "the affiliation of your team"),
                         ("your team's affiliation", "the affiliation of your team")),
    "day-of-week": (("the day of the week",), ("the day of the week", "what day of the week it is")),
    "day-of-month": (("the day of the month",), ("the day of the month", "what day of the month it is")),
}
FIXED_ATOMS = frozenset({
    *GESTURES, *POSES, *COLOURS, *GARMENTS, *PERSON_INFO, *COMPARISONS, *TALK, "count", "question",
    "robot", "robot-hand", "eyes", "user", "object",
})
"""Every atom a label may use besides the arena's words."""

KINDS = ("go", "take", "place", "deliver", "bring-me", "find-object", "find-person", "meet", "greet",
         "count-objects", "count-persons", "tell-object-property", "tell-person-info", "talk",
         "answer", "follow", "guide")
"""The clause kinds of docs/gpsr.md (refuse, a command naming nothing, is not generated)."""

MASS_NOUNS = frozenset({"food", "tableware", "stationery", "cutlery", "silverware", "kitchenware",
                        "clothing", "equipment", "luggage", "furniture"})
"""Classes said without "a" ("some food", "two food items"), whatever the list says."""

VERBS = {
    "go": ("go to", "navigate to", "move to", "head to"),
    "take": ("take", "get", "grasp", "fetch", "pick up"),
    "find": ("find", "locate", "look for", "search for"),
    "bring-me": ("bring me", "give me", "get me", "fetch me"),
    "deliver": ("bring", "give", "deliver", "hand"),
    "place": ("put {it} on", "place {it} on", "put {it} down on", "set {it} down on"),
    "guide": ("guide", "escort", "lead", "take"),
    "greet": ("greet", "salute", "say hello to", "introduce yourself to"),
    "tell": ("tell", "say"),
    "how-many": ("tell me how many", "let me know how many", "report to me how many"),
}
JOINERS = ("and", "then", "and then", "and after that")


def _a(phrase: str) -> str:
    """The phrase with "a" or "an" before it."""
    return ("an " if phrase[:1] in "aeiou" and not phrase.startswith(("uni", "use", "one")) else "a ") + phrase


def _cd(primitive: str, *slots: tuple[str, str | None]) -> str:
    """A CD as text; slots given None are left out (NIL)."""
    return "(" + " ".join([primitive, *(f"({n} {v})" for n, v in slots if v is not None)]) + ")"


def _person(**slots: str | None) -> str:
    """A PERSON description with only the slots given (NAME, GESTURE, POSE, COLOUR, GARMENT, AT)."""
    return _cd("PERSON", *((k.upper(), v) for k, v in slots.items()))


def _go(to: str) -> str:
    return _cd("PTRANS", ("ACTOR", "robot"), ("OBJECT", "robot"), ("TO", to))


def _look(at: str) -> str:
    return _cd("ATTEND", ("ACTOR", "robot"), ("OBJECT", "eyes"), ("TO", at))


def _act(primitive: str, **slots: str | None) -> str:
    """An act of the robot's as text (``from_`` is FROM; None is NIL, left out)."""
    return _cd(primitive, ("ACTOR", "robot"), *((k.rstrip("_").upper(), v) for k, v in slots.items()))


def _speak(what: str, to: str) -> str:
    return _act("SPEAK", object=what, to=to)


def _answer(question: str, of: str | None = None) -> str:
    return _cd("ANSWER", ("QUESTION", question), ("OF", of))


def _follow(actor: str, frm: str | None = None, to: str | None = None) -> str:
    """Follow: the robot moves itself by means of the person's own moving (docs/gpsr.md)."""
    return _act("PTRANS", object="robot", from_=frm, to=to, instrument=_cd("PTRANS", ("ACTOR", actor)))


def _plural_looking(said: str) -> bool:
    """Whether a listed object sounds plural ("the crisps", "the scissors"): "them", not "it"."""
    return said.endswith("s") and not said.endswith(("ss", "us", "is"))


class _Generator:
    """Draws the words of one arena with one random stream and builds clauses from them."""

    def __init__(self, arena: Arena, rng: random.Random) -> None:
        self.rng = rng
        self.rooms = arena.rooms
        self.locations = arena.locations
        self.placements = tuple(w for w in arena.locations if PLACEMENT in w.categories) or arena.locations
        self.names = arena.names
        self.classes = arena.classes
        self.objects = arena.objects
        self.stores = {w.name: c.removeprefix("stores-") for w in self.placements for c in w.categories
                       if c.startswith("stores-")}

    # ---------------------------------------------------------------- words

    def pick(self, options: Sequence[str]) -> str:
        return self.rng.choice(options)

    def word(self, pool: Sequence[Word], avoid: str | None = None) -> Word:
        """A word of the pool other than ``avoid`` (when the pool has another)."""
        choices = [w for w in pool if w.name != avoid] or list(pool)
        return self.rng.choice(choices)

    def place(self, avoid: str | None = None) -> tuple[Word, str]:
        """A room ("in the kitchen") or a location ("at the desk"), with its preposition."""
        if self.rng.random() < 0.5:
            return self.word(self.rooms, avoid), "in"
        return self.word(self.locations, avoid), "at"

    def destination(self, avoid: str | None = None) -> Word:
        """A room or location to go to."""
        return self.word(self.rooms if self.rng.random() < 0.5 else self.locations, avoid)

    def placement(self, avoid: str | None = None) -> Word:
        return self.word(self.placements, avoid)

    @staticmethod
    def said(w: Word) -> str:
        return w.said[0]

    def class_forms(self, c: Word) -> tuple[str, str, str]:
        """(indefinite singular, plural, singular) of a class: "a drink", "drinks", "drink";
        a mass noun is "some food", "food items", "food item"."""
        plural, one = c.said[0], c.said[-1]
        if one in MASS_NOUNS or one == plural:
            return f"some {one}", f"{one} items", f"{one} item"
        return _a(one), plural, one

    def thing(self, placement: Word | None = None) -> _Thing:
        """A listed object or a class in the singular; near a placement, often what it stores."""
        held = self.stores.get(placement.name) if placement else None
        objects = [o for o in self.objects if o.categories[0] == held]
        classes = [c for c in self.classes if c.name == held]
        if not (objects or classes) or self.rng.random() < 0.5:  # a class the list does not have
            objects, classes = list(self.objects), list(self.classes)
        if classes and (not objects or self.rng.random() < 0.4):
            c = self.rng.choice(classes)
            return _Thing(c.name, self.class_forms(c)[0], "it")
        o = self.rng.choice(objects)
        return _Thing(o.name, f"the {self.said(o)}", "them" if _plural_looking(self.said(o)) else "it")

    def gesture_or_pose(self, article: str = "the", plural: bool = False,
                        poses: float = 0.4) -> tuple[str, dict[str, str]]:
        """ "the waving person" / "sitting persons" (a pose ``poses`` of the time), and the
        PERSON slots it gives."""
        table, slot = (POSES, "pose") if self.rng.random() < poses else (GESTURES, "gesture")
        atom = self.rng.choice(list(table))
        phrase = self.pick(table[atom][1 if plural else 0])
        if plural:
            return phrase, {slot: atom}
        return (f"{article} {phrase}" if article == "the" else _a(phrase)), {slot: atom}

    def clothing(self, plural: bool = False) -> tuple[str, dict[str, str]]:
        """ "the person wearing a red shirt" / "people wearing red shirts"."""
        colour = self.rng.choice(list(COLOURS))
        garment = self.rng.choice(list(GARMENTS))
        dressed = f"{self.pick(COLOURS[colour])} {GARMENTS[garment][1 if plural else 0]}"
        how = self.pick(("wearing", "dressed in") if plural else ("wearing", "who is wearing", "dressed in"))
        if plural:
            text = f"{self.pick(('people', 'persons'))} {how} {dressed}"
        else:
            text = f"the person {how} {_a(dressed)}"
        return text, {"colour": colour, "garment": garment}

    # ---------------------------------------------------------------- object clauses

    def go(self, room: bool = False) -> _Clause:
        to = self.word(self.rooms) if room else self.destination()
        return _Clause(f"{self.pick(VERBS['go'])} the {self.said(to)}", (_go(to.name),), "go")

    def take(self) -> tuple[_Clause, _Thing]:
        p = self.placement()
        t = replace(self.thing(p), source=p.name)
        text = f"{self.pick(VERBS['take'])} {t.said} from the {self.said(p)}"
        return _Clause(text, (_act("GRASP", object=t.atom, from_=p.name, to="robot-hand"),), "take"), t

    def find_object(self, room: bool = True) -> tuple[_Clause, _Thing]:
        t = self.thing()
        verb = self.pick(VERBS["find"])
        if not room:
            return _Clause(f"{verb} {t.said}", (_look(t.atom),), "find-object"), t
        r = self.word(self.rooms)
        return _Clause(f"{verb} {t.said} in the {self.said(r)}", (_go(r.name), _look(t.atom)), "find-object"), t

    def bring_me(self) -> _Clause:
        p = self.placement()
        t = self.thing(p)
        if self.rng.random() < 0.15:
            text = f"bring {t.said} from the {self.said(p)} to me"
        else:
            text = f"{self.pick(VERBS['bring-me'])} {t.said} from the {self.said(p)}"
        return _Clause(text, (_act("ATRANS", object=t.atom, from_=p.name, to="user"),), "bring-me")

    def count_objects(self) -> _Clause:
        p = self.placement()
        held = self.stores.get(p.name)
        pool = [c for c in self.classes if c.name == held] if held and self.rng.random() < 0.5 else []
        c = self.rng.choice(pool or list(self.classes))
        plural = self.class_forms(c)[1]
        on = f"on the {self.said(p)}"
        text = self.pick((f"{self.pick(VERBS['how-many'])} {plural} there are {on}",
                          f"{self.pick(VERBS['how-many'])} {plural} are {on}",
                          f"tell me the number of {plural} {on}"))
        cds = (_go(p.name), _look(c.name), _speak(_answer("count", c.name), "user"))
        return _Clause(text, cds, "count-objects")

    def tell_object_property(self) -> _Clause:
        p = self.placement()
        how = self.pick(COMPARISONS)
        if self.rng.random() < 0.35:
            atom, noun = "object", self.pick(("object", "thing", "item"))
        else:
            c = self.rng.choice(self.classes)
            atom, noun = c.name, self.class_forms(c)[2]
        what, on = f"the {how} {noun}", f"on the {self.said(p)}"
        text = self.pick((f"tell me what is {what} {on}", f"tell me which is {what} {on}",
                          f"tell me what {what} {on} is", f"let me know which is {what} {on}"))
        cds = (_go(p.name), _look(atom), _speak(_answer(how, atom), "user"))
        return _Clause(text, cds, "tell-object-property")

    # ---------------------------------------------------------------- object follow-ups

    def take_it(self, t: _Thing) -> _Clause:
        verb = self.pick(VERBS["take"])
        text = f"pick {t.pronoun} up" if verb == "pick up" else f"{verb} {t.pronoun}"
        return _Clause(text, (_act("GRASP", object=t.atom, to="robot-hand"),), "take")

    def place_it(self, t: _Thing) -> _Clause:
        p = self.placement(avoid=t.source)
        text = f"{self.pick(VERBS['place']).format(it=t.pronoun)} the {self.said(p)}"
        return _Clause(text, (_act("PTRANS", object=t.atom, to=p.name),), "place")

    def deliver_it(self, t: _Thing) -> _Clause:
        verb = self.pick(VERBS["deliver"])
        roll = self.rng.random()
        if roll < 0.45:
            whom, to = "me", "user"
        elif roll < 0.75:
            r = self.word(self.rooms)
            text, slots = self.gesture_or_pose()
            whom, to = f"{text} in the {self.said(r)}", _person(**slots, at=r.name)
        else:
            n, (r, prep) = self.word(self.names), self.place(avoid=t.source)
            whom, to = f"{self.said(n)} {prep} the {self.said(r)}", _person(name=n.name, at=r.name)
        return _Clause(f"{verb} {t.pronoun} to {whom}", (_act("ATRANS", object=t.atom, to=to),), "deliver")

    def object_follow_ups(self, t: _Thing, taken: bool) -> list[_Clause]:
        """What happens to a found or taken object: take it, then put it somewhere or hand it over."""
        out = [] if taken else [self.take_it(t)]
        if taken or self.rng.random() < 0.75:
            out.append(self.place_it(t) if self.rng.random() < 0.4 else self.deliver_it(t))
        return out

    # ---------------------------------------------------------------- person clauses

    def find_person(self) -> tuple[_Clause, str]:
        r = self.word(self.rooms)
        text, slots = self.gesture_or_pose(self.pick(("the", "a")))
        who = _person(**slots, at=r.name)
        return _Clause(f"{self.pick(VERBS['find'])} {text} in the {self.said(r)}", (_look(who),), "find-person"), who

    def meet(self) -> tuple[_Clause, str]:
        n, (r, prep) = self.word(self.names), self.place()
        who = _person(name=n.name, at=r.name)
        return _Clause(f"meet {self.said(n)} {prep} the {self.said(r)}", (_look(who),), "meet"), who

    def greet(self) -> tuple[_Clause, str]:
        r = self.word(self.rooms)
        if self.rng.random() < 0.5:
            n = self.word(self.names)
            text, who = self.said(n), _person(name=n.name, at=r.name)
        else:
            text, slots = self.clothing()
            who = _person(**slots, at=r.name)
        said = f"{self.pick(VERBS['greet'])} {text} in the {self.said(r)}"
        return _Clause(said, (_speak('"hello"', who),), "greet"), who

    def count_persons(self) -> _Clause:
        r = self.word(self.rooms)
        text, slots = self.clothing(plural=True) if self.rng.random() < 0.35 else self.gesture_or_pose(plural=True)
        who = _person(**slots, at=r.name)
        prefix = self.pick(VERBS["how-many"])
        said = self.pick((f"{prefix} {text} are in the {self.said(r)}",
                          f"{prefix} {text} there are in the {self.said(r)}"))
        return _Clause(said, (_look(who), _speak(_answer("count", who), "user")), "count-persons")

    def tell_person_info(self) -> _Clause:
        info = self.pick(PERSON_INFO)
        here, prep = self.place()
        who = _person(at=here.name)
        what = f"the {info} of the person {prep} the {self.said(here)}"
        if self.rng.random() < 0.5:
            text, to = self.pick((f"tell me {what}", f"tell me what is {what}", f"let me know {what}")), "user"
        else:
            there, prep2 = self.place(avoid=here.name)
            to = _person(at=there.name)
            text = f"{self.pick(VERBS['tell'])} {what} to the person {prep2} the {self.said(there)}"
        return _Clause(text, (_look(who), _speak(_answer(info, who), to)), "tell-person-info")

    def talk_words(self, whom: str) -> tuple[str, str]:
        """Saying one of the talk items to ``whom``: the words and the SPEAK's OBJECT."""
        atom = self.rng.choice(list(TALK))
        as_object, as_clause = TALK[atom]
        if as_object and self.rng.random() < 0.5:  # "tell the time to them" is not said
            verb = "say" if whom == "them" else self.pick(VERBS["tell"])
            return f"{verb} {self.pick(as_object)} to {whom}", _answer(atom)
        return f"tell {whom} {self.pick(as_clause)}", _answer(atom)

    def talk(self) -> _Clause:
        r = self.word(self.rooms)
        text, slots = self.gesture_or_pose(poses=0)
        who = _person(**slots, at=r.name)
        said, what = self.talk_words(f"{text} in the {self.said(r)}")
        return _Clause(said, (_speak(what, who),), "talk")

    def answer(self) -> _Clause:
        r = self.word(self.rooms)
        text, slots = self.gesture_or_pose(poses=0)
        who = _person(**slots, at=r.name)
        quiz = self.pick(("the question of", "the quiz of", "a question of", "a quiz of", "a question from"))
        return _Clause(f"answer {quiz} {text} in the {self.said(r)}", (_speak(_answer("question"), who),), "answer")

    def follow(self) -> _Clause:
        if self.rng.random() < 0.5:
            n, frm = self.word(self.names), self.word(self.locations)
            to = self.word(self.rooms)
            text = f"follow {self.said(n)} from the {self.said(frm)} to the {self.said(to)}"
            return _Clause(text, (_follow(n.name, frm.name, to.name),), "follow")
        (here, prep), (text, slots) = self.place(), self.gesture_or_pose()
        who = _person(**slots, at=here.name)
        return _Clause(f"follow {text} {prep} the {self.said(here)}", (_follow(who),), "follow")

    def guide(self) -> _Clause:
        frm = self.word(self.locations)
        to = self.destination(avoid=frm.name)
        roll = self.rng.random()
        if roll < 0.4:
            n = self.word(self.names)
            text, who = self.said(n), n.name
        else:
            text, slots = self.clothing() if roll < 0.65 else self.gesture_or_pose()
            who = _person(**slots)
        said = f"{self.pick(VERBS['guide'])} {text} from the {self.said(frm)} to the {self.said(to)}"
        return _Clause(said, (_act("PTRANS", object=who, from_=frm.name, to=to.name),), "guide")

    # ---------------------------------------------------------------- person follow-ups

    def talk_to_them(self, who: str) -> _Clause:
        said, what = self.talk_words("them")
        return _Clause(said, (_speak(what, who),), "talk")

    def answer_them(self, who: str) -> _Clause:
        said = self.pick(("answer their question", "answer their quiz", "answer a question from them"))
        return _Clause(said, (_speak(_answer("question"), who),), "answer")

    def follow_them(self, who: str) -> _Clause:
        if self.rng.random() < 0.5:
            return _Clause("follow them", (_follow(who),), "follow")
        r = self.word(self.rooms)
        return _Clause(f"follow them to the {self.said(r)}", (_follow(who, None, r.name),), "follow")

    def guide_them(self, who: str) -> _Clause:
        to = self.destination()
        said = f"{self.pick(VERBS['guide'])} them to the {self.said(to)}"
        return _Clause(said, (_act("PTRANS", object=who, to=to.name),), "guide")

    def person_follow_ups(self, who: str) -> list[_Clause]:
        """One to three things to do with a person found: talk, answer, then follow or guide."""
        while True:
            chats: list[Callable[[str], _Clause]] = [self.talk_to_them, self.answer_them]
            self.rng.shuffle(chats)
            out = [f(who) for f in chats[:self.rng.choice((0, 0, 1, 1, 2))]]
            if self.rng.random() < 0.6:
                out.append((self.follow_them if self.rng.random() < 0.5 else self.guide_them)(who))
            if out:
                return out

    # ---------------------------------------------------------------- commands

    def command(self) -> list[_Clause]:
        """One command's clauses: a single clause, or a first clause and its follow-ups."""
        roll = self.rng.random()
        if roll < 0.55:
            return [self.single()]
        if roll < 0.7:
            first, t = self.take()
            return [first, *self.object_follow_ups(t, taken=True)]
        if roll < 0.8:
            first, t = self.find_object(room=True)
            return [first, *self.object_follow_ups(t, taken=False)]
        if roll < 0.85:
            go = self.go(room=True)
            first, t = self.find_object(room=False)
            return [go, first, *(self.object_follow_ups(t, taken=False) if self.rng.random() < 0.6 else [])]
        maker = self.pick(("find", "meet", "greet"))
        clause, who = {"find": self.find_person, "meet": self.meet, "greet": self.greet}[maker]()
        return [clause, *self.person_follow_ups(who)]

    def single(self) -> _Clause:
        makers: tuple[Callable[[], _Clause], ...] = (
            self.go, lambda: self.take()[0], lambda: self.find_object()[0], lambda: self.find_person()[0],
            lambda: self.meet()[0], lambda: self.greet()[0], self.count_objects, self.count_persons,
            self.tell_object_property, self.tell_person_info, self.talk, self.answer, self.follow,
            self.guide, self.bring_me)
        return self.rng.choice(makers)()

    def join(self, clauses: list[_Clause]) -> str:
        """The clauses as one command: "A and B", "A, then B", "A, B and then C", or now and
        then two sentences ("Find the waving person in the office. Then follow them.")."""
        texts = [c.text for c in clauses]
        if self.rng.random() < 0.05:
            texts[0] = "please " + texts[0]
        if len(texts) > 1 and self.rng.random() < 0.06:
            rest = self.chain([self.pick(("then ", "after that, ", "")) + texts[1], *texts[2:]])
            return f"{texts[0][0].upper()}{texts[0][1:]}. {rest[0].upper()}{rest[1:]}."
        return self.chain(texts)

    def chain(self, texts: list[str]) -> str:
        if len(texts) >= 3 and self.rng.random() < 0.4:
            return ", ".join(texts[:-1]) + self.pick((" and ", ", and ", " and then ", ", then ")) + texts[-1]
        joiners = self.rng.sample(JOINERS, len(texts) - 1)  # never "and then ... and then"
        return texts[0] + "".join(f"{self.pick((' ', ' ', ', '))}{j} {t}" for j, t in zip(joiners, texts[1:]))


def generate(arena: Arena, seed: int, count: int) -> list[Item]:
    """``count`` commands in ``arena``'s words, the same ones for the same seed."""
    gen = _Generator(arena, random.Random(seed))
    items = []
    for _ in range(count):
        clauses = gen.command()
        text = gen.join(clauses)
        cds = tuple(parse_all("\n".join(cd for c in clauses for cd in c.cds), "<generated>"))
        items.append(Item(text, cds, "+".join(c.kind for c in clauses)))
    return items


def atoms_of(cd: CD) -> set[str]:
    """Every atom a CD uses (quotes are not atoms), to check labels against the vocabulary."""
    out: set[str] = set()
    for _, v in cd.slots:
        if isinstance(v, CD):
            out |= atoms_of(v)
        elif isinstance(v, str):
            out.add(v)
    return out


def arena_atoms(arena: Arena) -> frozenset[str]:
    """The atoms a label in ``arena`` may use: the arena's words and the rulebook's."""
    words = (*arena.rooms, *arena.locations, *arena.names, *arena.classes, *arena.objects)
    return frozenset(w.name for w in words) | FIXED_ATOMS


def format_items(items: Sequence[Item], arena_name: str) -> str:
    """The labelled-file text of docs/gpsr.md: @arena, @kind when it changes, each command and
    its CDs indented under it."""
    lines = [f"# {len(items)} commands from benchmarks/gpsr_generator.py (gold CDs per docs/gpsr.md)",
             f"@arena {arena_name}"]
    kind = None
    for item in items:
        if item.kind != kind:
            kind = item.kind
            lines.append(f"@kind {kind}")
        lines.append(item.command)
        lines.extend(f"    {cd}" for cd in item.cds)
    return "\n".join(lines) + "\n"


def write_items(items: Sequence[Item], arena_name: str, path: Path) -> None:
    """Write ``items`` as a labelled command file."""
    path.write_text(format_items(items, arena_name), encoding="utf-8")


def main(argv: Sequence[str] | None = None) -> int:
    """The command line: an arena folder in, a labelled command file (or stdout) out."""
    ap = argparse.ArgumentParser(description="Generate GPSR commands with gold CDs (docs/gpsr.md).")
    ap.add_argument("arena", type=Path, help="an arena folder (maps/, names/, objects/)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--count", type=int, default=100)
    ap.add_argument("--out", type=Path, help="the file to write (stdout when absent)")
    args = ap.parse_args(argv)
    arena = read_arena(args.arena)
    items = generate(arena, args.seed, args.count)
    name = args.arena.resolve().name
    if args.out:
        write_items(items, name, args.out)
    else:
        sys.stdout.write(format_items(items, name))
    return 0
