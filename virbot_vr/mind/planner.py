"""The planner subsystem (the paper's section 3): the actions planner is the CLIPS rule base
in ``rules/*.clp``; the movements planner is Dijkstra over the house's place graph.

A goal CD goes in. The rules issue sub-task CDs and one micro-instruction at a time; the
robot's body carries each out (in the simulation) and reports what the simulation now shows,
which goes back into the rules as facts, until the goal is done or the rules give it up.
Every CD, query, answer, reply and action is an event.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import datetime, timedelta
from enum import StrEnum
from pathlib import Path
from typing import Protocol

import networkx as nx

from ..core.cd import ASK, CD, NIL, Filler, Quote
from ..core.english import GESTURES_SAID, counted, number, person_said, places_said, sentence, singular, where_is
from ..core.errors import VirbotError
from ..core.events import Event
from ..core.files import data_path
from ..core.vocabulary import MOVABLE, USER, Kind, Role, Vocabulary
from ..core.world import Appearance, WorldState
from .rulebase import RuleBase

RULE_FUNCTIONS = ("movements-planner", "place-node", "where-is", "path-length", "places-said", "room-of",
                  "spoken", "sentence", "counted", "people-said", "furniture-at", "one-said",
                  "gesture-said", "clock-said", "quiz-answer")
"""The Python functions the planner's rules may call: the best path, and the place node a
name stands for (:func:`~virbot_vr.core.world.resolve`, the rules keep no copy of it), the
sentence that says where a thing is (:func:`~virbot_vr.core.english.where_is`, the one a
question's answer says too), the length of the best path (a search goes to the nearest
likely place first) and the places searched, as people say them
(:func:`~virbot_vr.core.english.places_said`); the room a place is in; and English, decided
in :mod:`~virbot_vr.core.english` alone: a name as people say it ("the coffee table",
"Itzel"), a message as a sentence, a count ("three plates") and people described ("two
people waving")."""

KEEPS = "stores-"
"""A furniture item's vocabulary category ``stores-C`` says things of category C are kept
there (an arena's "object class kept there" column; the kitchen's own): where a search looks."""

MAX_ACTIONS = 200
"""A plan longer than this is a rule loop, not a plan."""


class Status(StrEnum):
    """How a micro-instruction or a goal ended: the body reports the first kind, the rules'
    ``done`` facts give the second. The rules receive and give each as its value, a symbol
    (``(outcome (ok FALSE) (why blocked))``), so the rule files read as before; what the
    robot says to people is the rules' sentences, never these words."""

    # a micro-instruction, as the body carried it out
    OK = "ok"
    BLOCKED = "blocked"
    """The way to the next place is blocked, even round the obstacle."""
    NOT_THERE = "not-there"
    """The thing to grasp is not where the plan believed, or out of reach."""
    STUCK = "stuck"
    """A door did not open."""
    EMPTY_HAND = "empty-hand"
    """Nothing to put down."""
    NOBODY = "nobody"
    """Nobody there to hand the thing to (also a goal's end: the recipient is not in the house)."""
    UNKNOWN_PLACE = "unknown-place"
    """Not a place of the house's graph (also a goal's end)."""
    # a goal, as the rules ended it
    ARRIVED = "arrived"
    DELIVERED = "delivered"
    PLACED = "placed"
    HOLDING = "holding"
    LOOKED = "looked"
    SAID = "said"
    ANSWERED = "answered"
    MOVED = "moved"
    """A movable furniture item pushed to the place."""
    FIXED = "fixed"
    """Furniture the robot cannot push (not of the vocabulary's category ``movable``)."""
    GUIDED = "guided"
    """A person taken somewhere, walking behind the robot."""
    FOLLOWED = "followed"
    """The robot went where a person walked, behind them, and stopped when they stopped."""
    LOST = "lost"
    """The person followed got away: they never stopped where the robot could reach them."""
    STOPPED = "stopped"
    """Told to stop: the goal under way was cancelled (it ends so, and so does the STOP)."""
    IDLE = "idle"
    """Told to stop with nothing under way."""
    OPENED = "opened"
    CLOSED = "closed"
    WHICH_WAY = "which-way"
    """A PROPEL with no RESULT: open or close? The robot asks."""
    ALREADY_THERE = "already-there"
    NO_PATH = "no-path"
    UNKNOWN_OBJECT = "unknown-object"
    SOMEONE_ELSE_HAS_IT = "someone-else-has-it"
    NOT_GIVEN = "not-given"
    """Its holder's hand held nothing the robot could take."""
    NOT_FOUND = "not-found"
    FOUND = "found"
    """A search (ATTEND to a thing) saw it."""
    NO_ANSWER = "no-answer"
    UNKNOWN = "unknown"
    """A where-is question about a thing the model has nowhere."""
    NO_RULE = "no rule applies"
    """Python's own: the rules neither acted nor ended the goal (never a rule's symbol)."""

    @classmethod
    def of(cls, symbol: object, where: str) -> Status:
        """The status a rule gave; a word the enum lacks is a mistake in the rule files."""
        try:
            return cls(str(symbol))
        except ValueError:
            raise VirbotError(f"the rules ended a goal with {symbol!r}, not a planner status "
                              f"({', '.join(s.value for s in cls if s is not cls.NO_RULE)})", where) from None


@dataclass(frozen=True)
class Outcome:
    """What the body reports for one micro-instruction (a result value, not an exception)."""

    status: Status
    t: float = 0.0
    """Simulation time when the action ended."""
    detail: str = ""
    """How it went, for the event stream (a detour around an obstacle)."""

    @property
    def ok(self) -> bool:
        return self.status is Status.OK


@dataclass(frozen=True)
class Knowledge:
    """What the robot knows besides what it sees: its clock, its team, the competition's quiz
    list (GPSR asks for each)."""

    clock: datetime | None = None
    """When the session starts; the robot's clock adds the session's time. None: no clock."""
    team: Mapping[str, str] = field(default_factory=dict)
    """name, country, affiliation."""
    quiz: tuple[tuple[str, str], ...] = ()
    """(question, answer) pairs."""


DAYS = ("Monday", "Tuesday", "Wednesday", "Thursday", "Friday", "Saturday", "Sunday")
MONTHS = ("January", "February", "March", "April", "May", "June", "July", "August", "September", "October",
          "November", "December")
TEAM_SAID = {"team-name": "My team's name is {}.", "team-country": "My team is from {}.",
             "team-affiliation": "My team's affiliation is {}."}
"""How the robot says what it knows of its team, by the question's atom (docs/gpsr.md)."""
QUIZ_MATCH = 0.5
"""How many of a quiz question's content words a question heard must share with it (and it
with the question) for the robot to take it as that question."""


def _ordinal(n: int) -> str:
    return f"{n}{'th' if 10 <= n % 100 <= 20 else {1: 'st', 2: 'nd', 3: 'rd'}.get(n % 10, 'th')}"


def clock_said(question: str, now: datetime) -> str:
    """The robot's answer to a question about the time or the date, ``now``."""
    day = f"{DAYS[now.weekday()]}, {MONTHS[now.month - 1]} {now.day}"
    if question == "time":
        return f"It is {now:%H:%M}."
    if question == "today":
        return f"Today is {day}."
    if question == "tomorrow":
        t = now + timedelta(days=1)
        return f"Tomorrow is {DAYS[t.weekday()]}, {MONTHS[t.month - 1]} {t.day}."
    if question == "day-of-week":
        return f"Today is {DAYS[now.weekday()]}."
    if question == "day-of-month":
        return f"Today is the {_ordinal(now.day)} of {MONTHS[now.month - 1]}."
    return ""


def _content(text: str) -> set[str]:
    """A question's words that carry its meaning (lower case, without the little words)."""
    little = {"the", "a", "an", "of", "in", "on", "is", "are", "was", "what", "which", "who", "how", "do", "does",
              "did", "to", "from", "and", "can", "be", "that", "it", "its", "for", "by", "with", "at", "you"}
    return {w for w in re.findall(r"[a-z0-9]+", text.lower()) if w not in little}


def quiz_answer(heard: str, quiz: Sequence[tuple[str, str]]) -> str:
    """The answer of the quiz question ``heard`` is (the one sharing most of its content
    words, each way at least :data:`QUIZ_MATCH`); "" when it is none of them."""
    words = _content(heard)
    best, best_score = "", 0.0
    for question, answer in quiz:
        q = _content(question)
        if not q or not words:
            continue
        shared = len(q & words)
        score = min(shared / len(q), shared / len(words))
        if score >= QUIZ_MATCH and score > best_score:
            best, best_score = answer, score
    return best


@dataclass(frozen=True)
class Measure:
    """An object's size and weight, what "the biggest", "the lightest" compare."""

    volume: float
    """Of its bounding box, cubic metres."""
    mass: float
    """Kilograms."""
    thickness: float
    """Its smallest extent, metres (a plate lying flat is thin)."""


class Body(Protocol):
    """The robot as the planner sees it: micro-instructions begun, then advanced over time."""

    def begin(self, op: str, obj: str, from_: str, to: str) -> Outcome | None:
        """Start one; an Outcome at once if it cannot start (a blocked way)."""
        ...

    def update(self, dt: float) -> Outcome | None:
        """Advance the current one by ``dt`` seconds; its Outcome when it ends."""
        ...

    def world(self) -> WorldState:
        """What the simulation shows now."""
        ...


@dataclass
class MovementsPlanner:
    """Dijkstra on the place graph, edge weight = length in metres."""

    graph: nx.Graph
    blocked: set[frozenset[str]] = field(default_factory=set)

    def best_global_path(self, a: str, b: str) -> tuple[str, ...] | None:
        g = self.graph
        if self.blocked:
            g = nx.restricted_view(g, [], [tuple(e) for e in self.blocked])
        try:
            return tuple(nx.dijkstra_path(g, a, b, weight="length"))
        except (nx.NetworkXNoPath, nx.NodeNotFound):
            return None


TEMPLATES = ("is", "at", "door", "category", "keeps", "observe", "observe-door", "forget", "goal",
             "outcome", "subtask", "query", "answer", "say", "action", "done", "description", "looks",
             "observe-looks", "sent-to", "measure", "stopped", "knows", "quiz-list", "heard")
"""The deftemplates the code asserts and reads: the planner's rule files must define them."""

_READ = ("subtask", "query", "answer", "say", "action", "done")
"""What one step of a plan reads back from the rules."""


class Planner:
    """The actions planner: rules loaded once, one goal at a time."""

    def __init__(self, vocabulary: Vocabulary, graph: nx.Graph, locate: Mapping[str, str],
                 cabinets: Iterable[str] = (), folder: Path | None = None,
                 measures: Mapping[str, Measure] | None = None, knowledge: Knowledge | None = None) -> None:
        """``locate``: furniture, rooms and place nodes -> the place node the robot stops at;
        ``cabinets``: the furniture with a door; ``measures``: each object's size and weight
        (the scene's, which SAPIEN builds it from)."""
        self.vocabulary = vocabulary
        self.knowledge = knowledge or Knowledge()
        self.now = 0.0
        """The session's time (s) at the step the rules are deciding: what the clock adds."""
        self.measures = dict(measures or {})
        self.cabinets = frozenset(cabinets)
        self.movements = MovementsPlanner(graph)
        self.locate = dict(locate)
        self.model = WorldState()
        """The world model the rules hold now: the goal under way's, as the body last showed it."""
        files = sorted((folder or data_path("rules")).glob("*.clp"))
        if not files:
            raise VirbotError("no rule files", str(folder or data_path("rules")))
        self.rules = RuleBase(files, {"movements-planner": self._path, "place-node": self._node,
                                      "where-is": self._where, "path-length": self._length,
                                      "places-said": self._places, "room-of": self._room,
                                      "spoken": self._spoken, "sentence": lambda t: sentence(str(t)),
                                      "counted": lambda n, noun: counted(int(n), str(noun)),
                                      "people-said": self._people_said, "furniture-at": self._furniture_at,
                                      "one-said": lambda noun: singular(str(noun).replace("-", " ")),
                                      "gesture-said": lambda g: GESTURES_SAID.get(str(g), "making no gesture"),
                                      "clock-said": self._clock_said,
                                      "quiz-answer": lambda w: quiz_answer(str(w), self.knowledge.quiz)})
        self.rules.require(TEMPLATES)
        self._count = 0

    def reset(self) -> None:
        """As built: goals counted from g1 again, no leg known blocked (a House reuses its
        planner, and its CLIPS engine, session after session)."""
        self._count = 0
        self.movements.blocked.clear()
        self.model = WorldState()

    def _clock_said(self, question: str) -> str:
        clock = self.knowledge.clock
        return "" if clock is None else clock_said(str(question), clock + timedelta(seconds=self.now))

    def _path(self, a: str, b: str) -> object:
        path = self.movements.best_global_path(str(a), str(b))
        return "no-path" if path is None else list(path)

    def _node(self, name: str) -> str:
        """The place node where the robot reaches ``name``: a furniture item's stop, a room's or
        node's own, or that of what holds or contains it (the model's); nil when none."""
        return self.model.place_node(str(name), self.locate) or "nil"

    def _where(self, name: str) -> str:
        """Where the model has ``name``, as a sentence for people (without its full stop)."""
        return where_is(str(name), self.model, self._spoken, kept=self.vocabulary.kept_in(str(name)))

    def _length(self, a: str, b: str) -> float:
        """Metres along the best path from node ``a`` to node ``b`` (a large number when none)."""
        path = self.movements.best_global_path(str(a), str(b))
        if path is None:
            return 1e9
        return float(sum(self.movements.graph.edges[u, v]["length"] for u, v in zip(path, path[1:])))

    def _places(self, *places: object) -> str:
        """The furniture searched (names, or multifields of them), in order, as a phrase: "on
        the nightstand in the bedroom and in the fridge in the kitchen"."""
        names = [str(q) for p in places for q in (p if isinstance(p, (tuple, list)) else (p,))]
        return places_said(names, self.model, self.cabinets, self._spoken)

    def _spoken(self, name: str) -> str:
        """How people name it ("the coffee table"); a room of an arena's layout without an entry by its words."""
        name = str(name)
        if self.vocabulary.kind(name) is not None:
            return self.vocabulary[name].spoken
        return f"the {name.replace('-', ' ')}"

    def _furniture_at(self, node: str) -> str:
        """The furniture item whose stop is place node ``node`` (the first by name), else the
        node's room: what the robot looks at and counts from where it stands."""
        node = str(node)
        items = sorted(f for f, n in self.locate.items() if n == node
                       and self.vocabulary.kind(f) is Kind.FURNITURE)
        return items[0] if items else (self.model.room(node) or "nil")

    def _room(self, place: str) -> str:
        """The room a place, a thing or a person is in, by the model; nil when none."""
        return self.model.room(str(place)) or "nil"

    def _people_said(self, n: int, pose: str, gesture: str, colour: str, garment: str) -> str:
        """People of a description (nil where it says nothing), counted: "two people waving"."""
        def said(v: object) -> str:
            return "" if str(v) == "nil" else str(v)
        return person_said(int(n), said(pose), said(gesture), said(colour), said(garment))

    def _assert_world(self, world: WorldState) -> None:
        rb = self.rules
        for entry in self.vocabulary:
            rb.assert_fact("is", name=entry.name, kind=entry.kind.value, role=entry.role.value,
                           number=number(entry.name).value)
        if USER in world.agents and self.vocabulary.kind(USER) is None:  # an arena's operator
            rb.assert_fact("is", name=USER, kind=Kind.PERSON.value, role=Role.PERSON.value,
                           number=number(USER).value)
        for thing, place in sorted(world.at.items()):
            rb.assert_fact("at", thing=thing, place=place)
        for box in sorted(self.cabinets):
            rb.assert_fact("door", of=box, state="open" if box in world.open else "closed")
        for person, looks in sorted(world.looks.items()):
            rb.assert_fact("looks", person=person, **_looks(looks))
        for question, said in TEAM_SAID.items():
            if (value := self.knowledge.team.get(question.removeprefix("team-"))):
                rb.assert_fact("knows", question=question, text=said.format(value))
        if self.knowledge.quiz:
            rb.assert_fact("quiz-list", size=len(self.knowledge.quiz))
        for thing, m in sorted(self.measures.items()):
            rb.assert_fact("measure", thing=thing, volume=m.volume, mass=m.mass, thickness=m.thickness)
        for entry in self.vocabulary.of_kind(Kind.OBJECT):
            for c in sorted(entry.categories):
                rb.assert_fact("category", name=entry.name, of=c)
        for entry in self.vocabulary.of_kind(Kind.FURNITURE):
            for c in sorted(entry.categories):
                if c == MOVABLE:  # the robot can push it elsewhere
                    rb.assert_fact("category", name=entry.name, of=c)
                if c.startswith(KEEPS) and entry.name in self.locate:
                    rb.assert_fact("keeps", place=entry.name, category=c.removeprefix(KEEPS),
                                   room=world.room_of.get(entry.name, "nil"))

    def start(self, goal: CD, body: Body, t: float = 0.0, after: CD | None = None,
              stopped: CD | None = None, by: str = "user") -> Execution:
        """Begin carrying out one goal CD (one at a time: the rules hold one plan). ``after``:
        the goal of the same command just before it; when that sent the robot somewhere, the
        rules are told (a ``sent-to`` fact): a look or a count there is of that place.
        ``stopped``: for a STOP, the goal it cancelled (a ``stopped`` fact), if any. ``by``:
        who asked for it (the rules speak to them: "you have the milk already")."""
        self._count += 1
        return Execution(self, goal, body, f"g{self._count}", t, after, stopped, by)

    def _observe(self, before: WorldState, after: WorldState) -> None:
        for thing, place in sorted(after.at.items()):
            if before.at.get(thing) != place:
                self.rules.assert_fact("observe", thing=thing, place=place)
        for thing in sorted(set(before.at) - set(after.at)):
            self.rules.assert_fact("forget", thing=thing)
        for box in sorted(after.open ^ before.open):
            self.rules.assert_fact("observe-door", of=box, state="open" if box in after.open else "closed")
        for person, looks in sorted(after.looks.items()):
            if before.looks.get(person) != looks:
                self.rules.assert_fact("observe-looks", person=person, **_looks(looks))

    def _news(self, facts: Mapping[str, list[dict]], seen: int, t: float) -> tuple[list[Event], int]:
        """The sub-tasks, queries, answers and replies issued since ``seen``, in order."""
        found: list[tuple[int, Event]] = []
        for f in facts["subtask"]:
            if f["seq"] > seen:
                cd = CD.of(f["primitive"], actor=f["actor"], object=f["object"], from_=f["from"], to=f["to"])
                if f["result"] != "nil":
                    cd = cd.with_slot("RESULT", CD.of("STATE", object=f["object"], value=f["result"]))
                found.append((f["seq"], Event(t, "planner", cd)))
        for f in facts["query"]:
            if f["seq"] > seen:
                found.append((f["seq"], Event(t, "planner", None,
                                              f"(MOVEMENTS-PLANNER get-best-global-path {f['from']} to {f['to']})")))
        for f in facts["answer"]:
            if f["seq"] > seen:
                found.append((f["seq"], Event(t, "planner", None,
                                              f"(best-global-path {' '.join(map(str, f['places']))})",
                                              {"path": list(map(str, f["places"]))})))
        for f in facts["say"]:
            if f["seq"] > seen:
                cd = CD.of("SPEAK", actor="robot", object=Quote(str(f["text"])))
                if f["to"] != "nil":
                    cd = cd.with_slot("TO", str(f["to"]))
                found.append((f["seq"], Event(t, "say", cd, str(f["text"]))))
        found.sort(key=lambda x: x[0])
        new_seen = max([seen, *(s for s, _ in found)])
        if found:
            self.rules.queue_call("forget-reported", new_seen)  # read once: later reads stay short
        return [e for _, e in found], new_seen


class Execution:
    """One goal being carried out: the rules decide, the body acts, frame by frame."""

    def __init__(self, planner: Planner, goal: CD, body: Body, gid: str, t: float, after: CD | None = None,
                 stopped: CD | None = None, by: str = "user") -> None:
        self.planner, self.goal, self.body, self.gid = planner, goal, body, gid
        self.done = False
        self.ok = False
        self.status: Status | None = None
        """How the goal ended, once :attr:`done`."""
        self._events: list[Event] = [Event(t, "planner", goal, "goal")]
        self._seen = 0
        self._action: dict | None = None
        self._actions = 0
        rb = planner.rules
        rb.reset()
        self.world = planner.model = body.world()
        planner._assert_world(self.world)
        described: dict[CD, str] = {}
        values = {k: self._filler(goal.get(k.upper()), described) for k in ("actor", "object", "from", "to")}
        result = goal.get("RESULT")
        if isinstance(result, CD) and result.primitive == "STATE":
            values["result"] = _atom(result.get("VALUE"))
        instrument = goal.get("INSTRUMENT")
        if isinstance(instrument, CD) and instrument.primitive == "PTRANS":  # follow: someone else walks
            if (leader := self._filler(instrument.get("ACTOR"), described)) not in (NIL, "robot"):
                values["leader"] = leader
        answer = goal.get("OBJECT")
        if isinstance(answer, CD) and answer.primitive == "ANSWER":
            values["question"] = _atom(answer.get("QUESTION"))
            values["of"] = self._filler(answer.get("OF"), described)
        rb.assert_fact("goal", id=gid, primitive=goal.primitive, by=by, **values)
        if after is not None and after.primitive == "PTRANS" and after.get("OBJECT") == "robot":
            if isinstance(to := after.get("TO"), str) and to != NIL:
                rb.assert_fact("sent-to", place=to)
        if stopped is not None:
            rb.assert_fact("stopped", primitive=stopped.primitive)
        self._decide(t)

    def _filler(self, v: Filler, described: dict[CD, str]) -> str:
        """A slot for the rules: :func:`_atom`, except that a person described by more than a
        name becomes a ``description`` fact the rules match people against, named by an id
        (the same description twice, the same id)."""
        if not (isinstance(v, CD) and v.primitive == "PERSON" and any(n != "NAME" for n, _ in v.slots)):
            return _atom(v)
        if v not in described:
            described[v] = f"{self.gid}-person-{len(described) + 1}"
            self.planner.rules.assert_fact("description", id=described[v], **{
                slot.lower(): value for slot in ("NAME", "POSE", "GESTURE", "COLOUR", "GARMENT", "AT")
                if isinstance(value := v.get(slot), str) and value != NIL})
        return described[v]

    def _decide(self, t: float) -> None:
        """Let the rules fire, then begin the next micro-instruction or end the goal."""
        rb = self.planner.rules
        self.planner.now = t
        while not self.done:
            facts = rb.run_and_read(_READ)
            news, self._seen = self.planner._news(facts, self._seen, t)
            self._events += news
            pending = [a for a in facts["action"] if a["status"] == "pending"]
            finished = facts["done"]
            if finished and not pending:
                d = finished[0]
                self._finish(t, d["ok"] == "TRUE", Status.of(d["why"], rb.where))
                return
            if not pending:
                self._finish(t, False, Status.NO_RULE)
                return
            self._actions += 1
            if self._actions > MAX_ACTIONS:
                raise VirbotError(f"the plan for {self.goal} ran past {MAX_ACTIONS} actions: a rule loops")
            self._action = pending[0]
            a = self._action
            outcome = self.body.begin(a["op"], a["object"], a["from"], a["to"])
            if outcome is None:
                return
            self._after(outcome, t)

    def _after(self, outcome: Outcome, t: float) -> None:
        a = self._action
        assert a is not None
        text = f"({a['op']} {a['object']} {a['from']} {a['to']})" \
            + ("" if outcome.ok else f" failed: {outcome.status}") + (f" {outcome.detail}" if outcome.detail else "")
        self._events.append(Event(t, "robot", None, text, {"ok": outcome.ok}))
        if a["op"] == "listen":  # what the person said when asked: heard, and told to the rules
            if outcome.detail:
                self._events.append(Event(t, "speech", None, outcome.detail, {"speaker": a["object"]}))
            self.planner.rules.assert_fact("heard", goal=self.gid, words=outcome.detail)
        if a["op"] == "move" and outcome.status is Status.BLOCKED:
            self.planner.movements.blocked.add(frozenset((a["from"], a["to"])))
        after = self.body.world()
        self.planner._observe(self.world, after)
        self.world = self.planner.model = after
        self.planner.rules.assert_fact("outcome", seq=a["seq"], ok="TRUE" if outcome.ok else "FALSE",
                                       why=outcome.status.value)
        self._action = None

    def _finish(self, t: float, ok: bool, status: Status) -> None:
        self.done, self.ok, self.status = True, ok, status
        self._events.append(Event(t, "planner", None, f"goal {'done' if ok else 'given up'}: {status}",
                                  {"goal": str(self.goal), "ok": ok}))

    def cancel(self, t: float) -> list[Event]:
        """Told to stop: the goal ends here, ``stopped``, whatever it was doing; its last events."""
        if not self.done:
            self._action = None
            self._finish(t, False, Status.STOPPED)
        out, self._events = self._events, []
        return out

    def advance(self, t: float, dt: float) -> list[Event]:
        """Let ``dt`` seconds pass for the robot; the events that happened."""
        if not self.done and self._action is not None:
            outcome = self.body.update(dt)
            if outcome is not None:
                self._after(outcome, t)
                self._decide(t)
        out, self._events = self._events, []
        return out


def _looks(a: Appearance) -> dict[str, str]:
    """A person's looks as the rules' slots: ``none`` where there is nothing to say."""
    return {"pose": a.pose or "none", "gesture": a.gesture or "none", "colour": a.colour or "none",
            "garment": a.garment or "none"}


def _atom(v: Filler) -> str:
    """What the rules receive for a slot: a quote's words, an atom; of a description, the
    person's name (the rules know people by name) or NIL; an answer still to find out is the
    question's unknown, ``?``."""
    if isinstance(v, Quote):
        return v.text
    if isinstance(v, CD):
        if v.primitive == "ANSWER":
            return ASK
        name = v.get("NAME") if v.primitive == "PERSON" else NIL
        return name if isinstance(name, str) else NIL
    return v
