"""Scoring one GPSR episode against what is true in the simulation.

The scorer reads the command's gold CDs (the generator's labels) and what the simulation
held while the robot worked: where the robot was, what its hand held, where each person
stood, what was said and to whom, and where every thing ended. It never reads the robot's
beliefs or its reading of the command. Each gold CD is one :class:`Check`, met in order:
a later step must be met at or after the moment the earlier one was. An answer is right when
it states the truth of the episode (the count, the name, the heaviest thing there), and a
command about something the episode does not hold is carried out by looking and saying so.
"""

from __future__ import annotations

import enum
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timedelta

from ..core.arena import Arena
from ..core.cd import CD
from ..mind.planner import Measure
from .staging import person_slots

NEAR_PERSON = 1.6
"""How near (m) the robot's base must come to a person to have met, told or found them."""
NEAR_THING = 1.6
"""How near (m) the robot's base must come to a thing it says it found."""
AT_STOP = 0.8
"""How near (m) a location's stop counts as being at the location."""
FOLLOW_END = 1.8
"""How near (m) the robot must end to the person it followed."""
NUMBERS = {w: i for i, w in enumerate(
    "zero one two three four five six seven eight nine ten eleven twelve thirteen fourteen fifteen".split())}
NUMBERS.update({"no": 0, "none": 0, "nobody": 0})
NOT_FOUND = re.compile(r"\b(not|no one|nobody|cannot|could not)\b", re.I)


class Miss(enum.Enum):
    """Why a step of a command was not carried out."""

    NOT_THERE = "never went there"
    NOT_NEAR = "never came near them"
    NOT_SAID = "said nothing of it"
    FALSE_REPORT = "said it was not there, but it was"
    MISSED_ABSENCE = "did not say it was not there"
    NOT_HELD = "never held it"
    NOT_PLACED = "did not put it there"
    NOT_GIVEN = "did not hand it over"
    WRONG_PERSON = "spoke to someone else"
    WRONG_ANSWER = "gave a wrong answer"
    NOT_LED = "the person did not end there"
    LOST = "did not end with the person it followed"
    REFUSED = "refused"
    CRASHED = "the robot's software failed"


@dataclass(frozen=True)
class Moment:
    """The simulation as it was when an event came: what the scorer reads."""

    t: float
    robot: tuple[float, float]
    room: str
    holds: str
    people: Mapping[str, tuple[float, float]]
    said: str = ""
    to: str = ""
    """Whom the words were said to ("" for no one in particular)."""


@dataclass(frozen=True)
class Ending:
    """Where the episode left everything."""

    supports: Mapping[str, str]
    """Object -> what it rests on (a furniture item or a room), not held or given."""
    given: Mapping[str, str]
    """Object -> the person holding it."""
    people_rooms: Mapping[str, str]
    people_xy: Mapping[str, tuple[float, float]]
    robot: tuple[float, float]


@dataclass(frozen=True)
class Truth:
    """The episode at its start: the arena's words and where everything was."""

    arena: Arena
    rooms: Mapping[str, tuple[float, float, float, float]]
    stops: Mapping[str, tuple[float, float]]
    """Location -> the floor point in front of it."""
    room_of: Mapping[str, str]
    """Location -> its room."""
    supports: Mapping[str, str]
    """Object -> the location it starts on."""
    people: Mapping[str, Mapping[str, str]]
    """Person -> NAME, POSE, GESTURE, COLOUR, GARMENT and AT (their location), ROOM."""
    user: str = "user"
    clock: datetime | None = None
    """When the episode started (what a time or a date said is judged by)."""
    team: Mapping[str, str] = field(default_factory=dict)
    quiz: Mapping[str, str] = field(default_factory=dict)
    """Question -> answer: the competition's list."""
    asks: Mapping[str, str] = field(default_factory=dict)
    """Person -> the quiz question they ask."""

    def class_of(self, thing: str) -> str:
        return next((o.categories[0] for o in self.arena.objects if o.name == thing), "")

    def said(self, thing: str) -> str:
        """How the lists write a word ("the tamarind water")."""
        for w in (*self.arena.objects, *self.arena.classes, *self.arena.names, *self.arena.locations,
                  *self.arena.rooms):
            if w.name == thing:
                return w.said[0]
        return thing.replace("-", " ")

    def fits(self, person: str, described: Mapping[str, str]) -> bool:
        """A person at the start fits a description (its AT a room or a location)."""
        facts = self.people[person]
        for slot, value in described.items():
            if slot == "AT":
                if value not in (facts["AT"], facts["ROOM"]):
                    return False
            elif facts.get(slot) != value:
                return False
        return True

    def who(self, person: CD | str) -> list[str]:
        """The people of the episode a description or name stands for."""
        if isinstance(person, CD):
            d = person_slots(person)
            return sorted(p for p in self.people if self.fits(p, d))
        if person == "user":
            return [self.user]
        return [person] if person in self.people else []

    def members(self, what: str, on: str | None) -> list[str]:
        """The objects of an object's name or a class ("object": any) on a location or in a room."""
        pool = [o.name for o in self.arena.objects if what in (o.name, o.categories[0], "object")]
        if on is None:
            return pool
        return [o for o in pool if on in (self.supports.get(o), self.room_of.get(self.supports.get(o, ""), ""))]


@dataclass(frozen=True)
class Check:
    """One gold CD of a command, met or not, with the reason it was not."""

    cd: CD
    ok: bool
    miss: Miss | None = None
    detail: str = ""

    def line(self) -> str:
        if self.ok:
            return f"ok    {self.cd}"
        return f"MISS  {self.cd}: {self.miss.value if self.miss else ''}{': ' + self.detail if self.detail else ''}"


@dataclass(frozen=True)
class Score:
    """A command's checks: carried out when all are met, partly when some are."""

    checks: tuple[Check, ...]

    @property
    def outcome(self) -> str:
        met = sum(c.ok for c in self.checks)
        return "carried out" if met == len(self.checks) else ("partly" if met else "failed")

    @property
    def first_miss(self) -> Check | None:
        return next((c for c in self.checks if not c.ok), None)


def _number(text: str) -> int | None:
    for word in re.findall(r"[a-z]+|\d+", text.lower()):
        if word.isdigit():
            return int(word)
        if word in NUMBERS:
            return NUMBERS[word]
    return None


def _mentions(text: str, words: str) -> bool:
    return re.search(r"\b" + re.escape(words.lower()) + r"\b", text.lower()) is not None


ANSWER_WORDS: Mapping[str, tuple[str, ...]] = {
    "waving": ("wav",), "raising-left-arm": ("left",), "raising-right-arm": ("right",),
    "pointing-left": ("left",), "pointing-right": ("right",),
    "sitting": ("sit", "seat"), "standing": ("stand",), "lying": ("lying", "lies"),
}
"""Words that say a pose or gesture in an answer (its stem): "she is pointing to the left"."""


class _Scorer:
    def __init__(self, truth: Truth, moments: Sequence[Moment], ending: Ending,
                 sizes: Mapping[str, Measure]) -> None:
        self.truth, self.moments, self.ending, self.sizes = truth, moments, ending, sizes
        self.cursor = 0
        self.heard = 0
        """The first moment whose words are still to be matched: each sentence meets one step."""
        self.here: str | None = None
        self.held: str | None = None
        self.absent = False
        """A thing to take was not there and the robot said so: what was to be done with it
        cannot be, and is not asked for."""
        self.met: dict[str, list[str]] = {}
        """A description (as text) -> the people it was found to be: "them" later."""

    # ---------------------------------------------------------------- moments
    def first(self, ok: object) -> int | None:
        """The first moment at or after the cursor where ``ok(moment)`` holds; moves the cursor."""
        for i in range(self.cursor, len(self.moments)):
            if ok(self.moments[i]):  # type: ignore[operator]
                self.cursor = i
                return i
        return None

    def at(self, m: Moment, place: str) -> bool:
        if place in self.truth.rooms:
            return m.room == place
        stop = self.truth.stops.get(place)
        return stop is not None and math.dist(m.robot, stop) <= AT_STOP

    def speech(self) -> list[Moment]:
        """What was said from the cursor on, past the words an earlier step was met by."""
        return [m for m in self.moments[max(self.cursor, self.heard):] if m.said]

    def used(self, m: Moment) -> None:
        """A step was met by these words: the steps after it are met later."""
        self.cursor = self.moments.index(m)
        self.heard = self.cursor + 1

    def people(self, who: object) -> list[str]:
        if not isinstance(who, (CD, str)):
            return []
        return self.met.get(str(who)) or self.truth.who(who)

    # ---------------------------------------------------------------- the checks
    def look(self, cd: CD, place: str | None) -> Check:
        """A look at a place before a count or a comparison there (the answer says what it
        saw): being there is the step."""
        ok = place is None or self.first(lambda m: self.at(m, place)) is not None
        return Check(cd, ok, None if ok else Miss.NOT_THERE)

    def check(self, cd: CD, then: CD | None = None) -> Check:
        p, obj, to = cd.primitive, cd.get("OBJECT"), cd.get("TO")
        if p == "PTRANS" and isinstance(cd.get("INSTRUMENT"), CD):
            return self.follow(cd)
        if p == "PTRANS" and obj == "robot":
            self.here = str(to)
            ok = self.first(lambda m: self.at(m, str(to))) is not None
            return Check(cd, ok, None if ok else Miss.NOT_THERE)
        if p == "PTRANS" and (isinstance(obj, CD) or obj in self.truth.people):
            return self.guide(cd)
        if p == "PTRANS":
            return self.place(cd, str(to))
        if p == "ATTEND" and _asks_about(then, to):
            return self.look(cd, person_slots(to).get("AT") if isinstance(to, CD) else self.here)
        if p == "ATTEND" and isinstance(to, CD):
            return self.find_person(cd, to)
        if p == "ATTEND":
            return self.find_thing(cd, str(to))
        if p == "GRASP":
            return self.take(cd, str(obj))
        if p == "ATRANS":
            return self.give(cd, str(obj), to)
        if p == "SPEAK":
            return self.speak(cd, obj, to)
        return Check(cd, False, Miss.REFUSED, "no check for this act")

    def find_thing(self, cd: CD, what: str) -> Check:
        """Found: a sentence naming one of the things there (a class: any of its members, or
        the class); not there: a sentence that says so, naming it."""
        there = self.truth.members(what, self.here)
        names = {self.truth.said(o) for o in self.truth.members(what, None)} | {self.truth.said(what)}
        for m in self.speech():
            if not any(_mentions(m.said, n) for n in names):
                continue
            if NOT_FOUND.search(m.said) is None:
                if there:
                    self.used(m)
                    return Check(cd, True)
                continue
            if there:
                return Check(cd, False, Miss.FALSE_REPORT, f"{', '.join(there)} there")
            self.used(m)
            return Check(cd, True)
        return Check(cd, False, Miss.NOT_SAID if there else Miss.MISSED_ABSENCE)

    def take(self, cd: CD, what: str) -> Check:
        frm = cd.get("FROM")
        pool = set(self.truth.members(what, str(frm) if isinstance(frm, str) and frm != "NIL" else None))
        if self.held and (self.held == what or self.truth.class_of(self.held) == what):
            pool.add(self.held)
        if not pool:  # nothing of it where the command says: carried out by saying so
            self.absent = any(NOT_FOUND.search(m.said) for m in self.speech())
            return Check(cd, self.absent, None if self.absent else Miss.MISSED_ABSENCE, "none there")
        i = self.first(lambda m: m.holds in pool)
        if i is None:
            return Check(cd, False, Miss.NOT_HELD)
        self.held = self.moments[i].holds
        return Check(cd, True)

    def place(self, cd: CD, to: str) -> Check:
        if self.absent and self.held is None:
            return Check(cd, True)
        thing = self.held or str(cd.get("OBJECT"))
        on = self.ending.supports.get(thing)
        ok = on == to
        return Check(cd, ok, None if ok else Miss.NOT_PLACED, f"the {self.truth.said(thing)} is at {on or 'the robot'}")

    def give(self, cd: CD, what: str, to: object) -> Check:
        frm = cd.get("FROM")
        if self.held is None:  # bring me X from P: the taking is in this step
            pool = self.truth.members(what, str(frm) if isinstance(frm, str) and frm != "NIL" else None)
            i = self.first(lambda m: m.holds in pool)
            self.held = self.moments[i].holds if i is not None else None
        if self.held is None:
            return Check(cd, self.absent, None if self.absent else Miss.NOT_HELD)
        whom = self.people(to) if isinstance(to, (CD, str)) else []
        if not whom:  # nobody there fits: the robot says so (and keeps the thing)
            ok = any(NOT_FOUND.search(m.said) for m in self.speech())
            return Check(cd, ok, None if ok else Miss.MISSED_ABSENCE)
        holder = self.ending.given.get(self.held)
        ok = holder is not None and holder in whom
        return Check(cd, ok, None if ok else Miss.NOT_GIVEN, f"held by {holder or 'nobody'}")

    def find_person(self, cd: CD, who: CD) -> Check:
        fitting = self.truth.who(who)
        if not fitting:
            ok = any(NOT_FOUND.search(m.said) for m in self.speech())
            return Check(cd, ok, None if ok else Miss.MISSED_ABSENCE)
        def near(m: Moment) -> list[str]:
            return [p for p in fitting if p in m.people and math.dist(m.robot, m.people[p]) <= NEAR_PERSON]

        i = self.first(lambda m: bool(near(m)))
        if i is None:
            return Check(cd, False, Miss.NOT_NEAR, " or ".join(fitting))
        # all who fit and whom it came near: the one it then speaks to or guides is one of them
        self.met[str(who)] = sorted({p for m in self.moments[i:] for p in near(m)})
        return Check(cd, True)

    def speak(self, cd: CD, what: object, to: object) -> Check:
        whom = self.people(to) if isinstance(to, (CD, str)) else [self.truth.user]
        if not whom:  # nobody there fits: carried out by saying so
            ok = any(NOT_FOUND.search(m.said) for m in self.speech())
            return Check(cd, ok, None if ok else Miss.MISSED_ABSENCE)
        said = [m for m in self.speech() if m.to in whom]
        if not said:
            others = {m.to for m in self.speech() if m.to}
            return Check(cd, False, Miss.WRONG_PERSON if others else Miss.NOT_SAID,
                         f"to {', '.join(sorted(others))}" if others else "")
        if not (isinstance(what, CD) and what.primitive == "ANSWER"):
            self.used(said[0])
            return Check(cd, True)
        return self.answer(cd, what, said)

    def answer(self, cd: CD, answer: CD, said: list[Moment]) -> Check:
        question, of = answer.get("QUESTION"), answer.get("OF")
        words = said[0].said
        self.used(said[0])
        if question == "count":
            if isinstance(of, CD):
                truth = len(self.truth.who(of))
            else:
                truth = len(self.truth.members(str(of), self.here))
            n = _number(words)
            ok = n == truth
            return Check(cd, ok, None if ok else Miss.WRONG_ANSWER, f"said {n}, there are {truth}")
        if question in ("name", "pose", "gesture") and isinstance(of, CD):
            people = self.truth.who(of)
            if not people:
                ok = NOT_FOUND.search(words) is not None
                return Check(cd, ok, None if ok else Miss.MISSED_ABSENCE)
            values = [self.truth.people[p][str(question).upper()] for p in people]
            ok = any(self._states(words, str(question), v) for v in values)
            return Check(cd, ok, None if ok else Miss.WRONG_ANSWER, f"{words!r}; true: {', '.join(values) or 'none'}")
        if question in ("biggest", "largest", "smallest", "heaviest", "lightest", "thinnest") and isinstance(of, str):
            best = self.best(str(question), of)
            ok = any(_mentions(words, self.truth.said(b)) for b in best)
            return Check(cd, ok, None if ok else Miss.WRONG_ANSWER,
                         f"{words!r}; true: {', '.join(best) or 'none there'}")
        if question == "question":
            asked = [self.truth.asks.get(p, "") for p in self.people(said[0].to)]
            answers = [self.truth.quiz[q] for q in asked if q in self.truth.quiz]
            told = next((m for m in said if any(a.lower() in m.said.lower() for a in answers)), None)
            if told is not None:  # after asking them for their question
                self.used(told)
                return Check(cd, True)
            return Check(cd, False, Miss.WRONG_ANSWER, f"{' / '.join(m.said for m in said[:2])!r}; true: "
                         f"{answers[0] if answers else 'nobody asked'}")
        expected = self.said_truth(str(question), said[0].t)
        if expected is not None:
            ok = any(_mentions(words, t) for t in expected)
            return Check(cd, ok, None if ok else Miss.WRONG_ANSWER, f"{words!r}; true: {' or '.join(expected)}")
        refused = NOT_FOUND.search(words) is not None or words.lower().startswith("sorry")
        return Check(cd, not refused, Miss.REFUSED if refused else None, words if refused else "")

    def said_truth(self, question: str, t: float) -> list[str] | None:
        """What a right answer to a question of the robot's knowledge says (any of them): the
        team's words, the time within two minutes, the day; None for a question with no truth
        to check against (what the robot is)."""
        if question.startswith("team-"):
            value = self.truth.team.get(question.removeprefix("team-"))
            return [value] if value else ["(no team)"]
        if self.truth.clock is None or question not in ("time", "today", "tomorrow", "day-of-week", "day-of-month"):
            return None if question == "about-yourself" else ["(no truth)"]
        now = self.truth.clock + timedelta(seconds=t)
        if question == "time":
            return [f"{(now + timedelta(minutes=m)):%H:%M}" for m in range(-2, 3)]
        day = now + timedelta(days=1) if question == "tomorrow" else now
        weekday = ("Monday Tuesday Wednesday Thursday Friday Saturday "
                   "Sunday").split()[day.weekday()]
        if question == "day-of-month":
            return [f"{day.day}th", f"{day.day}st", f"{day.day}nd", f"{day.day}rd"]
        return [weekday]

    def _states(self, words: str, question: str, value: str) -> bool:
        if question == "name":
            return _mentions(words, self.truth.said(value))
        if not value:
            return NOT_FOUND.search(words) is not None
        return any(stem in words.lower() for stem in ANSWER_WORDS.get(value, (value,)))

    def best(self, question: str, what: str) -> list[str]:
        """The things on the placement that answer a comparison: all that tie for it."""
        things = self.truth.members(what, self.here)
        if not things:
            return []
        sizes = self.sizes
        key = {"biggest": lambda o: sizes[o].volume, "largest": lambda o: sizes[o].volume,
               "smallest": lambda o: -sizes[o].volume, "heaviest": lambda o: sizes[o].mass,
               "lightest": lambda o: -sizes[o].mass, "thinnest": lambda o: -sizes[o].thickness}[question]
        top = max(key(o) for o in things)
        return [o for o in things if math.isclose(key(o), top)]

    def guide(self, cd: CD) -> Check:
        to = str(cd.get("TO"))
        who = self.people(_at_from(cd.get("OBJECT"), cd.get("FROM")))
        if not who:
            ok = any(NOT_FOUND.search(m.said) for m in self.speech())
            return Check(cd, ok, None if ok else Miss.MISSED_ABSENCE)
        ok = any(self._ended_at(p, to) for p in who)
        return Check(cd, ok, None if ok else Miss.NOT_LED, f"{' or '.join(who)} at {self._where(who)}")

    def follow(self, cd: CD) -> Check:
        instrument = cd.get("INSTRUMENT")
        who = self.people(_at_from(instrument.get("ACTOR"), cd.get("FROM")) if isinstance(instrument, CD) else None)
        if not who:
            ok = any(NOT_FOUND.search(m.said) for m in self.speech())
            return Check(cd, ok, None if ok else Miss.MISSED_ABSENCE)
        to = cd.get("TO")

        def arrived(p: str) -> bool:
            if isinstance(to, str) and to != "NIL":
                return self._ended_at(p, to)
            start = self.truth.stops.get(self.truth.people[p]["AT"])
            return start is not None and math.dist(self.ending.people_xy[p], start) > 1.0

        moved = [p for p in who if p in self.ending.people_xy and arrived(p)]
        if not moved:
            return Check(cd, False, Miss.NOT_LED, f"{' or '.join(who)} in {self._where(who)}")
        close = [p for p in moved if math.dist(self.ending.people_xy[p], self.ending.robot) <= FOLLOW_END]
        return Check(cd, bool(close), None if close else Miss.LOST)

    def _ended_at(self, person: str, place: str) -> bool:
        if place in self.truth.rooms:
            return self.ending.people_rooms.get(person) == place
        stop = self.truth.stops.get(place)
        return stop is not None and person in self.ending.people_xy and math.dist(self.ending.people_xy[person],
                                                                                    stop) <= 1.2

    def _where(self, who: Sequence[str]) -> str:
        return ", ".join(self.ending.people_rooms.get(p, "?") for p in who)


def score(cds: Sequence[CD], truth: Truth, moments: Sequence[Moment], ending: Ending,
          sizes: Mapping[str, Measure]) -> Score:
    """Each gold CD checked in order against the episode (``sizes``: object -> volume, mass,
    thickness, from the scene's object kinds: what a comparison is judged by)."""
    scorer = _Scorer(truth, moments, ending, sizes)
    return Score(tuple(scorer.check(cd, then) for cd, then in zip(cds, [*cds[1:], None])))


def _at_from(person: object, frm: object) -> object:
    """A described person to guide or follow FROM a place, without a place of their own: the
    one at that place."""
    if isinstance(person, CD) and person.get("AT") == "NIL" and isinstance(frm, str) and frm != "NIL":
        return CD("PERSON", (*person.slots, ("AT", frm)))
    return person


def _asks_about(cd: CD | None, thing: object) -> bool:
    """Whether ``cd`` asks a question about ``thing`` (how many, which is heaviest)."""
    if cd is None or cd.primitive != "SPEAK":
        return False
    answer = cd.get("OBJECT")
    return isinstance(answer, CD) and answer.primitive == "ANSWER" and answer.get("OF") == thing
