"""Step 2 of the paper's reading for one clause: its verb's first frame the words fill.

A clause (one verb and the words around it, :meth:`~.understanding.Language._clauses`) gives
its roles (what, where to, from where, to whom, the message, what is asked) from the things
named and the prepositions before them; the verb's first frame whose needs the roles meet is
filled into CDs. :class:`ClauseReader` is the part of :class:`~.understanding.Language` that
does this; the reading of a whole sentence (clauses, pronouns across them, N-best lists) is
the Language's.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..core.cd import CD, NIL, Filler, Quote
from ..core.vocabulary import PLACE_KINDS, Kind, Role, Vocabulary
from .lexicon import FRAME_VARIABLES, PREPOSITIONS, Frame, Lexicon, Verb
from .refusals import Refusal, missing
from .tokens import Token


@dataclass(slots=True)
class _Roles:
    """The roles one clause provides; None means absent, NIL means deictic."""

    objects: list[Filler] = field(default_factory=list)
    goal_place: Filler | None = None
    bare_place: Filler | None = None
    goal_person: Filler | None = None
    bare_person: Filler | None = None
    companion: Filler | None = None
    source: Filler | None = None
    target: Filler | None = None
    subject: Filler | None = None
    message: str | None = None
    purpose: Filler | None = None
    beneficiary: Filler | None = None
    """Who it is for ("greet him for me"): the person when no other is said."""
    question: str | None = None
    """What a question asks (count, name, lightest, time...): the ANSWER to find out."""

    def values(self) -> dict[str, Filler | None]:
        return {
            "place": self.goal_place if self.goal_place is not None else self.bare_place,
            "person": self.goal_person if self.goal_person is not None else
                      self.bare_person if self.bare_person is not None else self.beneficiary,
            "companion": self.companion, "source": self.source, "target": self.target,
            "subject": self.subject, "message": self.message, "purpose": self.purpose,
            "question": self.question,
        }


_UNSET: dict[str, Filler] = dict.fromkeys(FRAME_VARIABLES, NIL)
"""Every variable a frame may use, NIL until the sentence fills it."""
_VARIABLE_OF = {role: f"?{role}" for role in ("place", "person", "companion", "source", "target", "subject",
                                              "message", "purpose", "question")}
"""Each value of :meth:`_Roles.values` as the frame variable it binds."""


_ASKING = frozenset({"what", "who", "where", "which", "how", "is", "are", "does", "did", "do", "was", "were"})
"""Words before a person and a verb that make them a question's subject, not verb-final order."""

class ClauseReader:
    """One clause's CDs, against the vocabulary and lexicon of the :class:`Language` that is
    one (a base class: the clause reader has no state of its own)."""

    vocabulary: Vocabulary
    lexicon: Lexicon
    _robot_hands: Filler | None
    _said_acts: dict[str, str]
    """Message -> the verb that saying it is ("bonjour" -> greet)."""

    def _hands(self, actor: Filler) -> Filler:
        if actor == "robot" and self._robot_hands is not None:
            return self._robot_hands
        entry = self.vocabulary.entries.get(actor) if isinstance(actor, str) else None
        return entry.hands if entry and entry.hands else f"{actor}-hands"

    def _clause_cds(self, clause: list[Token], ws: list[str], speaker: str, last_object: str | None,
                    listener: Filler, asking: bool = False) -> tuple[list[CD], Refusal | None, CD | None]:
        """The clause's CDs, or why there are none; and the question it asked but did not
        speak the answer to ("find the smallest fruit", for a "tell me what it is" after).
        ``asking``: the clause asks whether it happened ("did you move the newspaper?"): a
        role it leaves unsaid is anything, no gap to refuse over."""
        verb_at = None
        for i, t in enumerate(clause):
            if t.kind == "verb":
                verb_at = i
                break
        if verb_at is None:
            return [], Refusal("a clause without a verb"), None
        verb = self.lexicon.verbs[clause[verb_at].value]
        roles = _Roles()
        before: list[Token] = []  # "From the desk, bring me an apple": the place counts too
        last = verb_at == len(clause) - 1  # the verb said last: "Jose please guide" (verb-final order)
        for at, t in enumerate(clause[:verb_at]):
            who = self._person(t, speaker)
            if who and at and clause[at - 1].kind == "goal":  # "To the person at the armchair, tell ...": whom
                before += [clause[at - 1], t]
                continue
            if t.kind == "described" and last:  # "there the waving person find": the one looked for
                before.append(t)
                continue
            if who and who != "robot" and roles.subject is None and t.kind != "described" \
                    and at == verb_at - 1 and t.end == clause[verb_at].start:
                roles.subject = who  # "John gave ...": right before the verb (a description there is a topic)
            elif t.kind == "described" and t.cd is not None:
                listener = t.cd  # "The kid in the patio has a riddle for you, answer it": for the kid
            elif t.kind == "goal" and at == verb_at - 1 and t.value == "to":
                continue  # "be kind enough to bring the candle": the infinitive's "to", no preposition
            elif not who and (t.kind in PREPOSITIONS or self._is_place(t)):
                before.append(t)
            elif t.kind == "entity" and self.vocabulary.role(t.value) == Role.OBJECT:
                last_object = t.value  # "Ketchup from the cabinet, bring it to me", "hammer, please take"
                before.append(t)
            elif who and last:
                before.append(t)
        after = clause[verb_at + 1:]
        if roles.subject is not None and not after \
                and not _ASKING.intersection(ws[:clause[verb_at].start]):  # "what is the mother doing": asked
            # "Emiliano meet please", "Jose please guide": verb-final order, the one acted on
            before.append(clause[verb_at - 1])
            roles.subject = None
        if verb.message:
            after = self._take_message(verb, after, ws, roles, speaker)
        self._fill(before + after, roles, speaker, last_object)
        if self._said_acts and (roles.message is not None or (not roles.objects and not verb.message
                                                               and verb.unsaid_object)):
            verb = self._said_act(verb, roles, [t for t in after if not self._names_person(t, speaker)], ws,
                                  listener != speaker)
        roles.question = roles.question or verb.asks or None
        if not roles.objects and last_object and verb.unsaid_object:
            roles.objects.append(last_object)  # "Grab the hammer. Place on the tool rack."
        if verb.unsaid_person and listener != speaker and roles.companion is None and roles.values()["person"] is None:
            roles.bare_person = listener  # "find the person waving and greet": greet that person
        values = roles.values()
        objects: list[Filler | None] = [*roles.objects] or [None]
        present = {k for k, v in values.items() if v is not None}
        if roles.objects:
            present.add("object")
        if roles.goal_place is not None:
            present.add("goal")
        frame = self._frame(verb, roles, values, present)
        if frame is None and asking:  # the act's frame it comes nearest, the rest NIL (not a question's)
            acts = [f for f in verb.frames if not any(v == "?" for cd in f.cds for _, v in cd.slots)]
            frame = min(acts, key=lambda f: len(f.needs - present)) if acts else None
        if frame is None:
            said = " ".join(ws[clause[verb_at].start:clause[verb_at].end])
            fixed = self._cannot_carry(verb, present, clause[verb_at + 1:], said)
            if fixed is not None:
                return [], fixed, None
            return [], Refusal(f"{verb.name!r} needs {self._wanted(verb)}: {self._said(present)}",
                               f"Sorry, you said '{said}' but not {missing(verb, present)}."), None
        uses = frame.uses
        where = values["place"]
        if where is not None and where != NIL and "?place" not in uses and isinstance(where, str):
            # "In the garage, greet the person in red"
            described = [v for v in values.values()
                         if isinstance(v, CD) and v.primitive == "PERSON" and v.get("AT") == NIL]
            if described and all(v == described[0] for v in described[1:]):
                person = described[0]
                values = {k: person.with_slot("AT", where) if v == person else v for k, v in values.items()}
        actor = roles.subject or "robot"
        bindings = dict(_UNSET)
        bindings["?actor"], bindings["?speaker"], bindings["?listener"] = actor, speaker, listener
        bindings["?hands"] = self._hands(actor)
        for k, v in values.items():
            if v is not None:
                bindings[_VARIABLE_OF[k]] = v
        if roles.message is not None:
            bindings["?message"] = Quote(roles.message)
        answer: Filler = NIL
        if roles.question is not None:
            asked = values["target"] if "?target" in uses or "?answer" in uses else None
            of = (("OF", asked),) if asked not in (None, NIL) else ()
            answer = CD("ANSWER", (("QUESTION", roles.question), *of))
        bindings["?answer"] = answer
        cds: list[CD] = []
        builds = frame.builds
        for obj in (objects if "?object" in uses else objects[:1]):
            bindings["?object"] = NIL if obj is None else obj
            cds += [build(bindings) for build in builds]
        return cds, None, answer if isinstance(answer, CD) and "?answer" not in uses else None

    def _said_act(self, verb: Verb, roles: _Roles, rest: list[Token], ws: list[str], someone: bool) -> Verb:
        """The act a told message is to someone ("say bonjour to Robin", "wish her a good
        afternoon from me": greet her), or a given one ("give her a friendly hello"); to the
        one named before when the act may leave them unsaid and ``someone`` was ("find the
        waving person, say hi"); ``verb`` itself when the message is a message."""
        said = roles.message.split() if roles.message else [ws[k] for t in rest if t.kind != "goal"
                                                            for k in range(t.start, t.end)]
        if said and said[0] in self.lexicon.determiners:
            said.pop(0)
        act = self._said_acts.get(" ".join(said))
        if act is None or (roles.values()["person"] is None
                           and not (someone and self.lexicon.verbs[act].unsaid_person)):
            return verb
        roles.message = None
        return self.lexicon.verbs[act]

    def _cannot_carry(self, verb: Verb, present: set[str], after: list[Token], said: str) -> Refusal | None:
        """"Bring me the fridge": a verb that carries things, said of what no hand carries
        first (furniture that does not move, a room): the real reason."""
        if "object" in present or not any("object" in f.needs for f in verb.frames):
            return None
        first = next((t.value for t in after if t.kind == "entity"
                      and self.vocabulary.kind(t.value) not in (Kind.PERSON, None)), None)
        why = {Kind.FURNITURE: "it does not move", Kind.ROOM: "it is a room"}
        kind = self.vocabulary.kind(first) if first is not None else None
        if first is None or kind not in why or (after and after[0].kind in PREPOSITIONS):
            return None
        target = first
        return Refusal(f"{target} is not a thing to carry ({kind})",
                       f"Sorry, I cannot {said} {self.vocabulary[target].spoken}: {why[kind]}.")

    def _frame(self, verb: Verb, roles: _Roles, values: dict[str, Filler | None], present: set[str]) -> Frame | None:
        """The first frame of ``verb`` the clause's roles fill (None: none does); ``values``
        is adjusted to it."""
        # A frame that takes the target takes a bare place as that target, not also as where:
        # "push the chair" pushes the chair; "look at the tv" is no "look for X in R".
        bare_target = roles.goal_place is None and values["place"] == roles.target
        for frame in verb.frames:
            have = present - {"place"} if "?target" in frame.uses and bare_target else present
            if frame.needs <= have:
                break
        else:
            return None
        if "?target" in frame.uses and bare_target:
            values["place"] = None
        target = values["target"]
        if isinstance(target, str) and values["place"] not in (None, NIL) \
                and self.vocabulary.kind(target) == Kind.PERSON:
            target = CD.of("PERSON", name=target)  # "In the study, meet Emiliano": Emiliano in the study
        if isinstance(target, CD) and target.primitive == "PERSON" and target.get("AT") == NIL \
                and isinstance(values["place"], str) and {"?place", "?target"} <= frame.uses:
            # "In the kitchen, how many people are waving?": where they are, not a go-there
            values["target"] = target.with_slot("AT", values["place"])
            values["place"] = None
            frame = next((f for f in verb.frames if f.needs <= present - {"place"}), frame)
        if "?place" not in frame.uses and "?source" in frame.uses and values["source"] is None \
                and values["place"] is not None:
            values["source"] = values["place"]  # "bring me the candle on the desk": from there
        return frame

    def _person(self, t: Token, speaker: str) -> Filler | None:
        if t.kind == "described":
            return t.cd
        if t.kind == "speaker":
            return speaker
        if t.kind == "robot":
            return "robot"
        if t.kind == "entity" and self.vocabulary.kind(t.value) in (Kind.PERSON, Kind.ROBOT):
            return t.value
        return None

    def _names_person(self, t: Token, speaker: str) -> bool:
        """A word for a person, named or not ("Mary", "me", "the person", "waving")."""
        return (self._person(t, speaker) is not None or t.kind in ("person_deictic", "described")
                or (t.kind == "entity" and self.vocabulary.kind(t.value) == Kind.GESTURE))

    def _take_message(self, verb: Verb, after: list[Token], ws: list[str], roles: _Roles,
                      speaker: str) -> list[Token]:
        """Split "tell the father that the food is ready" into the recipient and the quoted
        message; the message keeps the words as said."""
        rest = list(after)
        recipient: list[Token] = []
        if any(t.kind in ("info", "compare", "talk") or (t.kind, t.value) == ("verb", "describe") for t in after):
            return rest  # "tell me the name of ...", "say the time to ...": a question, no message
        if rest and (self._person(rest[0], speaker) or rest[0].kind == "person_deictic"):  # tell PERSON / her ...
            recipient, rest = rest[:1], rest[1:]
        elif len(rest) > 1 and rest[0].kind == "goal" and self._person(rest[1], speaker):  # tell to PERSON ...
            recipient, rest = rest[:2], rest[2:]
        else:                                                 # say ... to PERSON
            # The message ends at the last "to" followed only by words for one person
            # ("to the person waving"), perhaps with where they are ("at the sink": that
            # needs no slot, reaching the recipient is the planner's part).
            end = len(rest)
            if end >= 2 and rest[-2].kind in ("goal", "transparent") and self._is_place(rest[-1]):
                end -= 2
            at = end
            while at > 0 and self._names_person(rest[at - 1], speaker):
                at -= 1
            if 0 < at < end and (rest[at - 1].kind == "goal" or (  # "say hello for Marcia" (Spanish "para")
                    rest[at - 1].kind == "for" and self._person(rest[at], speaker) not in (None, speaker))):
                recipient, rest = rest[at - 1:at + 1], rest[:at - 1]
                if recipient[0].kind == "for":
                    recipient[0] = recipient[0]._replace(kind="goal")
        if rest:
            # The message is the words as said, those the clause ignores too ("tell dad to go
            # to the kitchen": "to go" is a filler elsewhere), after the person ("say to Mateo hello").
            start = recipient[-1].end if recipient and recipient[0] is after[0] else rest[0].start
            said = list(ws[start:rest[-1].end])
            while said and said[0] in ("that", "to", "about"):
                said.pop(0)
            if said:
                roles.message = " ".join(said)
        return recipient

    def _is_place(self, t: Token) -> bool:
        return t.kind == "place_deictic" or (t.kind == "entity" and self.vocabulary.kind(t.value) in PLACE_KINDS)

    def _fill(self, toks: list[Token], roles: _Roles, speaker: str, last_object: str | None) -> None:
        prep: str | None = None
        asking = False
        people: list[Filler] = []  # the persons said so far, for "is she sitting or standing"
        asked_of: Filler | None = None
        for t in toks:
            if t.kind in ("info", "compare", "talk"):
                # "the name of P", "the lightest drink": what follows is what is asked about
                roles.question = roles.question or t.value
                roles.target, asking = None, t.kind != "talk"
                asked_of = people[-1] if people and t.kind == "info" else None
                continue
            if t.kind in PREPOSITIONS:
                prep = None if t.kind == "transparent" else t.kind
                continue
            if t.kind in ("unknown", "verb") or (prep is None and (t.kind == "robot" or (
                    t.kind == "entity" and self.vocabulary.kind(t.value) == Kind.ROBOT))):
                continue  # "tell me something about you, robot": the robot is spoken to
            value, role = self._mention(t, speaker, last_object)
            if role is None:
                continue
            if role == Role.PERSON:
                people.append(value)
            if asking and role != Role.PLACE:
                roles.target, asking = value, False
                if role == Role.OBJECT and value not in roles.objects:
                    roles.objects.append(value)
                prep = None
                continue
            if prep is None and roles.target is None:
                roles.target = value
            if prep == "source":
                roles.source = roles.source if roles.source is not None else value
            elif role == Role.PERSON:
                if prep == "with":
                    roles.companion = roles.companion if roles.companion is not None else value
                elif prep == "goal":
                    roles.goal_person = roles.goal_person if roles.goal_person is not None else value
                elif prep == "for":
                    roles.beneficiary = roles.beneficiary if roles.beneficiary is not None else value
                elif roles.bare_person is None:
                    roles.bare_person = value
            elif role == Role.PLACE or (role == Role.OBJECT and prep == "goal"):
                if prep == "goal":
                    roles.goal_place = roles.goal_place if roles.goal_place is not None else value
                elif roles.bare_place is None:
                    roles.bare_place = value
            elif role == Role.OBJECT and prep == "for":
                roles.purpose = roles.purpose if roles.purpose is not None else value
            elif role == Role.OBJECT:
                if value not in roles.objects:
                    roles.objects.append(value)
            prep = None
        if asking and roles.objects:  # "which fruit on the desk is the thinnest": asked before
            roles.target = roles.objects[-1]
            if roles.target == NIL and any(t.kind == "thing_deictic" and t.value in self.lexicon.describe.any_object
                                           for t in toks):  # "which object on the shelf is the heaviest": any
                roles.target = roles.objects[-1] = "object"
        elif asking and asked_of not in (None, speaker):  # "whether the person at the desk is sitting or standing"
            roles.target = asked_of

    def _mention(self, t: Token, speaker: str, last_object: str | None) -> tuple[Filler, Role | None]:
        """(value, role) of something named or pointed at; None for a word that names nothing."""
        if t.kind == "described" and t.cd is not None:
            return t.cd, Role.PERSON
        if t.kind == "any_object":
            return t.value, Role.OBJECT
        if t.kind == "entity":
            return t.value, self.vocabulary.role(t.value)
        if t.kind in ("speaker", "robot"):
            return self._person(t, speaker) or NIL, Role.PERSON
        if t.kind == "place_deictic":
            return NIL, Role.PLACE
        if t.kind == "person_deictic":
            return NIL, Role.PERSON
        if t.kind == "thing_deictic":
            if t.value in self.lexicon.anaphoric and last_object:
                return last_object, Role.OBJECT
            return NIL, Role.OBJECT
        return "", None

    @staticmethod
    def _wanted(verb: Verb) -> str:
        return " or ".join("+".join(sorted(f.needs)) or "nothing" for f in verb.frames)

    @staticmethod
    def _said(present: set[str]) -> str:
        return "the sentence gives " + ("+".join(sorted(present)) if present else "nothing")
