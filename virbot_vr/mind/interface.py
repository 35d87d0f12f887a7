"""The human/robot interface (the paper's section 2): percepts and utterances in; chosen
readings, fused commands, script events, answers and goals for the planner out.

It sits on the event stream: the replay feeds it each perception and speech event as the
simulation produces them, and it appends what it understood. A spoken command with NIL
slots waits until the fusion window after the words has passed, so that pointing just after
"put it there" still counts.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from ..core.cd import CD, NIL, Quote
from ..core.events import Event
from ..core.world import WorldState
from ..language.understanding import Language
from .answers import answer
from .fusion import Fusion, Timed
from .memory import Memory
from .scripts import Script, ScriptTracker, load_scripts

QUESTIONS = frozenset({"LOC", "POSSESS", "DOING", "ISA"})
_KEEP_GESTURES_S = 10.0
ANSWER_GESTURE_S = 8.0
"""How long after the robot's question a new gesture alone is taken as the answer: later, the
person has moved on (a pointing half a minute on is about something else)."""
ANSWER_WORDS_S = 60.0
"""How long after it a name alone ("the cup") is taken as the answer."""
MENTIONS = 8
"""How many fused commands fusion reads "it" from, most recent last. The rules take the
latest thing said before the command, so a few are plenty (commands fuse out of order only
within one fusion window), and what each fusion asserts stays the same over a long session."""


@dataclass
class _Pending:
    t: float
    end: float
    speaker: str
    cds: tuple[CD, ...]
    deixis: str = ""
    """How the words pointed: "this" (at hand), "that" (shown), "it" (said before), or ""."""
    answer: str | None = None
    """What the speaker named in answer to the robot's question about these commands."""
    since: float = float("-inf")
    """Gestures before this moment do not count (those the robot already found unclear)."""
    question: bool = False
    """A question about a thing shown ("what is that?"): answered once fused, not carried out."""


@dataclass(frozen=True)
class _Asked:
    """A command the robot asked about ("Which one do you mean, the cup or the glass?"): the
    speaker's next words or gesture may complete it."""

    t: float
    speaker: str
    cd: CD
    deixis: str
    question: bool


@dataclass
class Interface:
    language: Language
    fusion: Fusion
    tracker: ScriptTracker
    world: WorldState
    window_after: float = 2.0
    """Seconds to wait after an utterance before fusing it (the rule file's `after`)."""
    gestures: list[Timed] = field(default_factory=list)
    mentioned: list[Timed] = field(default_factory=list)
    """The last :data:`MENTIONS` fused commands, oldest first."""
    pending: list[_Pending] = field(default_factory=list)
    asked: _Asked | None = None
    """The command the robot last asked about, until answered, replaced or called off."""
    memory: Memory = field(default_factory=Memory)
    """Every act the stream showed: what questions about the past are answered from."""
    now: float = 0.0
    """The latest moment the interface was given: nothing it says is dated before it (the
    stream's clock never goes back)."""

    @classmethod
    def create(cls, language: Language, world: WorldState, fusion: Fusion | None = None,
               scripts: Mapping[str, Script] | None = None) -> Interface:
        """``fusion`` and ``scripts``, built once, may serve interface after interface (fusion
        resets its rule engine for every command): a House passes its own."""
        fusion = fusion or Fusion(language.vocabulary)
        window = next(iter(fusion.rules.facts("fusion-window")), {"after": 2.0})
        tracker = ScriptTracker(scripts if scripts is not None else load_scripts(language), language)
        return cls(language, fusion, tracker, world, float(window["after"]))

    # -- inputs
    def percept(self, t: float, cd: CD, meant: Sequence[tuple[str, float]] = ()) -> list[Event]:
        """A CD the simulation showed: pointing is kept for fusion (with ``meant``, the
        things it may mean and their likelihoods), every act feeds the scripts, and
        completed acts move things in the world state."""
        self.now = max(self.now, t)  # the percept itself is in the stream at t already
        events = self.tick(t)
        if cd.primitive == "ATTEND":
            self.gestures.append(Timed(t, cd, tuple(meant)))
            if self.asked is not None and cd.get("ACTOR") == self.asked.speaker \
                    and self.asked.t < t <= self.asked.t + ANSWER_GESTURE_S:
                events += self._answered(t, t, None, "pointed again")  # shown, this time clearly
        self.world = self.world.apply(cd)
        events += self._observe(cd, t)
        return events + self.tracker.goals(t)

    def speech(self, t: float, speaker: str, nbest: Sequence[str], end: float | None = None,
               script: Script | None = None) -> list[Event]:
        """An utterance (its N-best list, best first): read in the speaker's script context,
        or in ``script``'s when given."""
        self.now = max(self.now, t)
        events = self.tick(t)
        end = t if end is None else end
        if self.asked is not None and self.asked.speaker == speaker and t <= self.asked.t + ANSWER_WORDS_S:
            answer = next(((h, f) for h in nbest if (f := self.language.fragment(h)) is not None), None)
            if answer is not None:
                return events + self._answered(t, end, answer[1].name, f"chose {answer[0]!r}: the answer")
        kind = self.language.social(nbest[0]) if nbest else None
        if kind is not None:  # "thank you": answered in kind, nothing to do
            self.memory.heard(t, speaker, nbest[0])
            return events + [Event(t, "answer", CD.of("SPEAK", actor="robot", object=Quote(kind), to=speaker), kind,
                                   {"basis": "social", "question": nbest[0], "to": speaker})]
        context = self.tracker.accept(script or self.tracker.context(speaker), self.world, speaker)
        choice = self.language.choose(nbest, speaker, context)
        verdicts = [{"hypothesis": r.hypothesis, "verdict": v} for r, v in zip(choice.readings, choice.verdicts)]
        if choice.chosen is None:
            # Not a command, but perhaps what a script expects someone to say ("the food is ready").
            for h in nbest:
                said_events = self._observe(CD.of("SPEAK", actor=speaker, object=Quote(h), to="robot"), t)
                if said_events:
                    self.memory.heard(t, speaker, h)
                    return events + [Event(t, "language", None, f"chose {h!r}: a step of a script",
                                           {"verdicts": verdicts, "speaker": speaker})] + said_events \
                        + self.tracker.goals(t)
            return events + [Event(t, "language", choice.cds[0], "none of the hypotheses makes sense",
                                   {"verdicts": verdicts})]
        said = choice.chosen.hypothesis
        self.memory.heard(t, speaker, said)
        events.append(Event(t, "language", None, f"chose {said!r}"
                            + (f" in the context of {context.script.name}" if context.script else ""),
                            {"verdicts": verdicts, "speaker": speaker}))
        events += self._observe(CD.of("SPEAK", actor=speaker, object=Quote(said), to="robot"), t)
        questions = [cd for cd in choice.chosen.cds if cd.primitive in QUESTIONS or cd.get("MODE") == "?"]
        commands = tuple(cd for cd in choice.chosen.cds if cd not in questions)
        deixis = self.language.deixis(said)
        for q in questions:
            events.append(Event(t, "language", q))
            if "OBJECT" in q.slot_names() and q.get("OBJECT") == NIL:  # "what is that?", "where is it?"
                self.pending.append(_Pending(t, end, speaker, (q,), deixis, question=True))
            else:
                events += self.answer(t, q, speaker)
        for cd in commands:
            events.append(Event(t, "language", cd))
            events += self._observe(CD.of("SPEAK", actor=speaker, object=cd, to="robot"), t)
        if commands:
            if self.asked is not None and self.asked.speaker == speaker:
                self.asked = None  # a new command (or "stop"): the question is dropped
            if any(cd.primitive == "STOP" for cd in commands):
                self.pending = [p for p in self.pending if p.speaker != speaker]
            self.pending.append(_Pending(t, end, speaker, commands, deixis))
        return events + self.tick(t)

    def _observe(self, cd: CD, t: float) -> list[Event]:
        """A CD to the scripts, which know the world as the interface does (an inferred step
        must not contradict it)."""
        self.tracker.world = self.world
        return self.tracker.observe(cd, t)

    def _answered(self, t: float, end: float, name: str | None, how: str) -> list[Event]:
        """The speaker answered the robot's question: a name, or a deictic word or gesture
        that new pointing settles. The command asked about is fused again, from now."""
        asked = self.asked
        assert asked is not None
        self.asked = None
        self.pending.append(_Pending(t, end, asked.speaker, (asked.cd,), asked.deixis, name, asked.t,
                                     question=asked.question))
        return [Event(t, "language", asked.cd, how, {"speaker": asked.speaker})] + self.tick(t)

    def answer(self, t: float, question: CD, speaker: str = "user") -> list[Event]:
        """The answer; and when the robot must go and see first, the goal of doing so."""
        a = answer(question, self.tracker, self.world, self.memory, speaker, t)
        said = Event(t, "answer", a.cd, a.text, {"basis": a.basis, "question": str(question), "to": speaker})
        if a.goal is None:
            return [said]
        return [said, Event(t, "fusion", a.goal, "to find out", {"goal": True, "speaker": speaker})]

    # -- time
    def tick(self, t: float) -> list[Event]:
        """Fuse the commands whose window has closed by ``t``."""
        events: list[Event] = []
        due = [p for p in self.pending if not _needs_gesture(p.cds) or t >= p.end + self.window_after]
        for p in due:
            self.pending.remove(p)
            events += self._fuse(p, t)
        self.gestures = [g for g in self.gestures if g.t >= t - _KEEP_GESTURES_S]
        if t != float("inf"):
            self.now = max(self.now, t)
            events += self.tracker.expire(t)
        return events

    def waiting(self) -> float | None:
        """When the last command waiting for its fusion window will be fused; None when none waits."""
        due = [p.end + self.window_after if _needs_gesture(p.cds) else self.now for p in self.pending]
        return max(due) if due else None

    def finish(self, t: float) -> list[Event]:
        """The end of the stream: fuse whatever still waits."""
        return self.tick(float("inf")) if self.pending else []

    def _fuse(self, p: _Pending, t: float) -> list[Event]:
        events = []
        at = max(self.now, min(t, p.end + self.window_after) if _needs_gesture(p.cds) else t)
        gestures = [g for g in self.gestures if g.t >= p.since]
        for cd in p.cds:
            fused = self.fusion.fuse(cd, p.t, p.end, p.speaker, gestures, self.world, self.mentioned, p.answer,
                                     p.deixis)
            how = ", ".join(f"{slot.upper()} from {how}" for slot, _, how in fused.filled)
            if fused.asked:
                events.append(Event(at, "fusion", fused.cd, "asks: the gestures do not settle it",
                                    {"asks": fused.slot}))
                self.asked = _Asked(at, p.speaker, cd, p.deixis, p.question)
                continue
            if p.question:
                events.append(Event(at, "fusion", fused.cd, f"({how})" if how else ""))
                events += self.answer(at, fused.cd, p.speaker)
                continue
            events.append(Event(at, "fusion", fused.cd, f"({how})" if how else "",
                                {"goal": True, "speaker": p.speaker}))
            self.mentioned.append(Timed(p.t, fused.cd))
            del self.mentioned[:-MENTIONS]
            events += self._observe(fused.cd, at)
        return events + self.tracker.goals(at)


def _needs_gesture(cds: Sequence[CD]) -> bool:
    return any(cd.get(s) == NIL for cd in cds for s in ("OBJECT", "TO") if s in cd.slot_names())
