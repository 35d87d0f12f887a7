"""Multimodal fusion: a spoken command's NIL slots filled by gestures close in time.

The decisions live in CLIPS rules (``fusion/*.clp``: the time window, which gesture fills
which slot, when to ask); this module turns CDs and the world state into facts and the
rules' answers back into one CD: the completed command, or the SPEAK that asks the user.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from ..core.cd import CD, NIL, Quote
from ..core.files import data_path
from ..core.vocabulary import Vocabulary
from ..core.world import WorldState
from .rulebase import RuleBase

_SLOTS = ("ACTOR", "OBJECT", "FROM", "TO")


@dataclass(frozen=True)
class Fused:
    cd: CD
    """The completed command, or the robot's SPEAK asking what was meant."""
    filled: tuple[tuple[str, str, str], ...]
    """(slot, value, how): how is pointing, mentioned, answer, held or world."""
    asked: bool
    slot: str = ""
    """The slot asked about (``object``, ``to``), when the robot asks."""


@dataclass(frozen=True)
class Timed:
    """A CD with the moment it happened (seconds)."""

    t: float
    cd: CD
    meant: tuple[tuple[str, float], ...] = ()
    """A gesture's things it may mean, with their likelihoods (perception's candidates)."""

    @property
    def candidates(self) -> tuple[tuple[str, float], ...]:
        """What a gesture may mean: perception's candidates, else its TO alone, surely."""
        if self.meant:
            return self.meant
        to = self.cd.get("TO")
        return ((to, 1.0),) if isinstance(to, str) else ()


TEMPLATES = ("command", "gesture", "mentioned", "at", "within", "held", "answer", "filled", "ask", "question",
             "fusion-window")
"""The deftemplates the code asserts and reads: the fusion rule files must define them."""


class Fusion:
    """The fusion rule base, loaded once; :meth:`fuse` is cheap to call again and again."""

    def __init__(self, vocabulary: Vocabulary, folder: Path | None = None) -> None:
        self.vocabulary = vocabulary
        self.rules = RuleBase(sorted((folder or data_path("fusion")).glob("*.clp")))
        self.rules.require(TEMPLATES)
        self.rules.reset()
        self.questions = {(q["slot"], q["why"]): q["text"] for q in self.rules.facts("question")}

    def role(self, name: str) -> str:
        """The role the rules match a gesture or mention by: the vocabulary's, as a symbol."""
        return self.vocabulary[name].role.value

    def fuse(self, command: CD, t: float, end: float, speaker: str, gestures: Sequence[Timed],
             world: WorldState, mentioned: Sequence[Timed] = (), answer: str | None = None,
             deixis: str = "") -> Fused:
        """Complete ``command`` (said from ``t`` to ``end``) from the ATTEND gestures, what
        was mentioned before, what the speaker named in ``answer`` to the robot's question
        about it, what they hold when the words said ``this`` (``deixis``: this, that, it or
        ""; "that" is what a gesture shows, never what was said); FROM from the world state."""
        rb = self.rules
        rb.reset()  # back to the rule file's facts (window, questions) alone
        slots = {s.lower(): _atom(command.get(s)) for s in _SLOTS}
        instrument = command.get("INSTRUMENT")  # follow: someone else walks, the robot goes along
        leader = _atom(instrument.get("ACTOR")) if isinstance(instrument, CD) and instrument.primitive == "PTRANS" \
            else NIL
        rb.assert_fact("command", id="c", time=t, end=end, speaker=speaker, primitive=command.primitive,
                       leader=leader, deixis=deixis or NIL, **slots)
        for thing in sorted(x for x, where in world.at.items() if where == speaker and x in self.vocabulary):
            rb.assert_fact("held", thing=thing, by=speaker)
        if answer is not None and answer in self.vocabulary:
            rb.assert_fact("answer", name=answer, role=self.role(answer))
        for i, g in enumerate(gestures):
            if g.cd.primitive != "ATTEND":
                continue
            for k, (target, weight) in enumerate(g.candidates):
                for role in self.vocabulary[target].roles if target in self.vocabulary else ():
                    rb.assert_fact("gesture", id=f"g{i}.{k}.{role.value}", time=g.t, actor=_atom(g.cd.get("ACTOR")),
                                   target=target, role=role.value, weight=weight)
        for m in mentioned:
            obj = m.cd.get("OBJECT")
            if isinstance(obj, str) and obj in self.vocabulary:
                rb.assert_fact("mentioned", name=obj, role=self.role(obj), time=m.t)
        # Only where the things in play are: the robot, the command's object, the answer, what
        # was pointed at or mentioned (the whole house would cost more than the rules).
        relevant = {"robot", slots["object"], answer, *(n for g in gestures for n, _ in g.candidates),
                    *(m.cd.get("OBJECT") for m in mentioned)}
        for thing in sorted(x for x in relevant if isinstance(x, str) and x in world.at):
            rb.assert_fact("at", thing=thing, place=world.at[thing])
        for thing in sorted(x for x in relevant if isinstance(x, str) and x in world.room_of):
            rb.assert_fact("within", thing=thing, room=world.room_of[thing])
        facts = rb.run_and_read(("filled", "ask"))
        # only the slots the CD has: a STOP has no OBJECT for "it" to fill
        filled = tuple(sorted((f["slot"], f["value"], f["how"]) for f in facts["filled"]
                              if str(f["slot"]).upper() in command.slot_names()))
        asks = sorted(facts["ask"], key=lambda a: a["slot"] != "object")
        if asks:
            a = asks[0]
            text = self.questions.get((a["slot"], a["why"]), "What do you mean?")
            for i, option in enumerate(a["options"], 1):
                text = text.replace(f"~{i}", self.vocabulary[str(option)].spoken)
            return Fused(CD.of("SPEAK", actor="robot", object=Quote(text), to=speaker), filled, True, str(a["slot"]))
        cd = command
        for slot, value, _ in filled:
            cd = cd.with_slot(slot.upper(), value)
        return Fused(cd, filled, False)


DESCRIBED = "described"
"""A slot holding a person described (``(PERSON (GESTURE waving))``): said, so not NIL, and
no gesture or world fact fills it; the planner finds who fits."""


SAID = "said"
"""A slot holding words or an act rather than a name (a message's quote, a question's
ANSWER): said, so not NIL, and nothing fusion fills."""


def _atom(v: object) -> str:
    if isinstance(v, CD) and v.primitive == "PERSON":
        return DESCRIBED
    if isinstance(v, (CD, Quote)):
        return SAID
    return v if isinstance(v, str) else NIL
