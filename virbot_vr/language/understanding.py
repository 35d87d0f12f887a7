"""Natural language understanding: a sentence becomes CDs, the paper's two-step process.

1. Find the main verb and take its primitive from the verb lexicon (``lexicon.toml``).
2. Fill the slots from the rest of the sentence: the things named, the prepositions before
   them, deictic words (left NIL for fusion), the speaker.

Everything a recogniser or a polite person adds and that names nothing (please, now, as fast
as you can, uh, repeated words) is dropped, so many sentences give the same CD. An N-best list
is read best first; the first hypothesis that makes sense wins, and when none does the robot
asks the user to repeat.
"""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from ..core.cd import CD, NIL, Filler, Quote
from ..core.errors import VirbotError
from ..core.files import data_path, display, scene_dir
from ..core.vocabulary import PLACE_KINDS, Kind, Vocabulary, load_vocabulary
from .clause import ClauseReader
from .descriptions import COPULAS, describe
from .discourse import revise, undo_slips, without_remarks
from .lexicon import DEICTICS, PREPOSITIONS, Lexicon, Verb, load_lexicon
from .refusals import Refusal, Unlikely, unknown_proper_name
from .tokens import Token


@dataclass(frozen=True)
class Reading:
    """What one hypothesis means, or why it means nothing."""

    hypothesis: str
    cds: tuple[CD, ...]
    problem: str = ""
    """Empty when the hypothesis makes sense in the house; otherwise why not."""
    ignored: tuple[str, ...] = ()
    """Words that named nothing known (insertions, unknown words)."""
    say: str = ""
    """What the robot tells the person about the problem ("" to ask them to repeat)."""

    @property
    def ok(self) -> bool:
        return not self.problem


@dataclass(frozen=True)
class Choice:
    """The outcome of an N-best list: the chosen reading (None: ask to repeat) and every
    reading with the reason it was kept or rejected."""

    chosen: Reading | None
    readings: tuple[Reading, ...]
    verdicts: tuple[str, ...]
    cds: tuple[CD, ...]


@dataclass(frozen=True)
class Fragment:
    """Words that are no sentence but answer one: a thing named ("the cup"), or shown
    ("that one", "there": a gesture says which)."""

    name: str | None
    """The thing named; None for a deictic word alone."""


_CALLS = frozenset({"robot", "hey", "please", "so", "and", "tell", "me", "say", "can", "you", "could"})
"""Words before a question that only address the robot ("robot, tell me: is the fridge open?")."""
_ASKING = frozenset({"is", "are", "was", "were", "what", "what's", "whats", "where", "where's", "does", "do", "did"})
_STATE_ASKS = frozenset({"is", "are", "was", "were"})
"""What a question about a state opens with ("was", "were": how things were)."""
_HAVE = frozenset({"have", "has", "hold", "holds", "got"})
_AFTERWORDS = frozenset({"now", "please", "still", "already", "right", "yet"})
_ANYONE = frozenset({"anyone", "anybody", "someone", "somebody"})
_BEFORE = frozenset({"before", "earlier", "first", "then", "at first"})
"""What "where was the newspaper before?" may end with."""
_WH = frozenset({"where", "what", "who", "which", "whether", "if"})
_INTRO = frozenset({"robot", "hey", "please", "so", "and", "tell", "me", "us", "say", "can", "could", "would", "you",
                    "do", "know", "let", "i", "wonder", "want", "to", "like", "need", "you'd", "mind", "telling"})
_COPULAS = frozenset({"is", "are", "am"})


def _anyones(cd: CD) -> CD:
    """An act read as the robot's made anyone's: its actor and the actor's hands left open."""
    if cd.get("ACTOR") != "robot":
        return cd
    for slot, value in cd.slots:
        if value == "robot" or value == "robot-hand":
            cd = cd.with_slot(slot, NIL)
    return cd


def _asked_outright(words: list[str]) -> list[str]:
    """An embedded question asked outright: "could you tell me where the letters are" is
    "where are the letters", "do you know what the mother is doing" is "what is the mother
    doing"; a question already outright stays (fillers that only address the robot dropped)."""
    i = next((k for k, w in enumerate(words) if w in _WH), None)
    if i is None or not all(w in _INTRO for w in words[:i]):
        while words and words[0] in _CALLS:
            words = words[1:]
        return words
    rest = words[i:]
    if rest[0] in ("whether", "if"):
        rest = rest[1:]  # "tell me whether the fridge is open": "the fridge is open"
        j = next((k for k, w in enumerate(rest) if w in _COPULAS), None)
        return [rest[j], *rest[:j], *rest[j + 1:]] if j else rest
    j = next((k for k, w in enumerate(rest) if w in _COPULAS), None)
    if j is not None and j > 1:  # "where the letters are": the copula goes after the wh-word
        return [rest[0], rest[j], *rest[1:j], *rest[j + 1:]]
    return rest
_DOOR_STATES = {"open": "open", "opened": "open", "closed": "closed", "shut": "closed"}
PROXIMAL = frozenset({"this", "these", "this one", "this thing", "these ones"})
DISTAL = frozenset({"that", "those", "that one", "that thing", "those ones"})
"""The deictic words that mean the thing shown over there: a gesture says which, never what
was said before (that is "it")."""
"""The deictic words that mean the thing at hand (held), not the one shown over there."""
_FRAGMENT_FILLERS = frozenset({"ignore", "hesitation", "correction", "goal", "transparent", "sentence"})
"""What an answer of one name may hold besides the name ("no, the cup please", "on the table")."""


# ----------------------------------------------------------------------------- the reader

SENTENCE = "§"
"""The word that ends a sentence in a normalised hypothesis (a full stop, ? ! or ;)."""
_VARIABLE = re.compile(r"(\?[a-z][\w'-]*)")
_PUNCT = str.maketrans({c: " " for c in ",:¿¡()[]{}\"“”/\\*&+=<>|~`_"} | {c: f" {SENTENCE} " for c in ".;!?"}
                       | {"’": "'"})


_ACCENTS = dict.fromkeys(range(0x300, 0x370))
"""The combining accents of Unicode, dropped from a decomposed letter ("é" is "e" and one of these)."""


def normalise(text: str) -> list[str]:
    """Lower-case words, punctuation dropped, consecutive repeats merged ("the the"); the end
    of a sentence is the word :data:`SENTENCE`."""
    out: list[str] = []
    last = ""
    if not text.isascii():  # "José" is the arena's Jose: accents dropped, as the arena's names drop them
        text = unicodedata.normalize("NFKD", text).translate(_ACCENTS)
    for w in text.translate(_PUNCT).lower().replace("-", " ").split():
        if "'" in w:  # a quote around a word, not an apostrophe in it ("'hello'", "it's")
            w = w.strip("'")
            if not w:
                continue
        if w != last:
            out.append(w)
            last = w
    while out and out[-1] == SENTENCE:
        out.pop()
    return out


_PAST = frozenset({"came", "went", "gone", "got", "ran", "left", "arrived", "walked"})
"""Go words that tell what someone did, not what the robot is to do ("Kevin just came home")."""
_WISHING = frozenset({"needs", "wants", "wishes", "has", "would", "likes", "hopes"})
"""Words that say where someone wants to go ("Robin needs to get to the kitchen")."""
_SAID_BACK = frozenset({"what", "which", "number", "result", "total", "amount", "count", "integer"})
"""Words of a "tell me what it is", "tell me the number" that only ask for the answer found."""

_SPELT = 5
"""The shortest word a slip of the keys is looked for in (and the shortest it may become)."""
_LETTERS = "abcdefghijklmnopqrstuvwxyz"


_UNSPELT = frozenset({"ignore", "clause", "sentence", "correction", "hesitation", "yes_no", "negation"})
"""Kinds of phrase no slip is read as: words that name nothing ("shell" is no slip of "shall")."""


def _slips(w: str) -> set[str]:
    """Every word one slip of the keys from ``w``: a letter left out (not the last: "served"
    is no slip of "serve"), added, or two neighbours swapped; a letter changed only in longer
    words ("dying" is no slip of "doing")."""
    cuts = [(w[:i], w[i:]) for i in range(len(w) + 1)]
    out = {a + b[1:] for a, b in cuts if len(b) > 1} | {a + b[1] + b[0] + b[2:] for a, b in cuts if len(b) > 1} \
        | {a + c + b for a, b in cuts for c in _LETTERS}
    if len(w) > _SPELT:
        out |= {a + c + b[1:] for a, b in cuts if b for c in _LETTERS}
    return out


def _subsumes(general: CD, cd: CD) -> bool:
    """Whether ``cd`` says nothing ``general`` does not (every slot it fills, ``general``
    fills the same way): the same act said again."""
    return all(general.get(slot) == value for slot, value in cd.slots if value != NIL)


def _asked_then_done(cds: list[CD]) -> list[CD]:
    """"Where's the hagelslag? Find it for me.": the question is the find that follows it.
    "Who is at the desk? Tell me their name.": the person there is looked at and named."""
    if not any(cd.primitive == "LOC" for cd in cds):
        return cds
    out: list[CD] = []
    for cd in cds:
        answer = cd.get("OBJECT") if cd.primitive == "SPEAK" else None
        last = out[-1] if out else None
        if last is not None and last.primitive == "LOC" and last.get("OBJECT") == "?" and isinstance(answer, CD) \
                and answer.primitive == "ANSWER" and answer.get("OF") == NIL and answer.get("QUESTION") == "name":
            person = CD.of("PERSON", at=last.get("AT"))
            out[-1] = CD.of("ATTEND", actor="robot", object="eyes", to=person)
            cd = cd.with_slot("OBJECT", answer.with_slot("OF", person))
        out.append(cd)
    looked = {cd.get("TO") for cd in out if cd.primitive == "ATTEND"}
    if not looked:
        return out
    looked |= {p.get("NAME") for p in looked if isinstance(p, CD)}  # "Mateo is where? Find him in the study."
    return [cd for cd in out if not (cd.primitive == "LOC" and cd.get("AT") == "?" and cd.get("OBJECT") in looked)]


def _replaced(cd: CD, swap: dict[Filler, Filler]) -> CD:
    """``cd`` with the fillers of ``swap`` replaced, at any depth."""
    return CD(cd.primitive, tuple((n, swap[v] if v in swap else _replaced(v, swap) if isinstance(v, CD) else v)
                                  for n, v in cd.slots))


def _negated(clause: list[Token]) -> bool:
    """A clause that says what not to do: a negation before its verb ("don't go to the
    kitchen"), not one trailing after it ("say hello to Fleur, she'll be cross if you don't")."""
    for t in clause:
        if t.kind == "negation":
            return True
        if t.kind == "verb":
            return False
    return False


_RELATIVES = frozenset({"which", "that", "who"})
"""Words after a thing's name that say something of it: the word before is no adjective."""


def _names_nothing(hypothesis: str, word: str, ignored: tuple[str, ...]) -> Reading:
    """The refusal of a hypothesis whose ``word`` stands where a name belongs."""
    return Reading(hypothesis, (), f"{word!r} names nothing in the house", ignored,
                   f"Sorry, I do not know what '{word}' is.")


def _counts_nothing(cd: CD) -> bool:
    """A count said with nothing to count (an answer of how many, of nothing)."""
    answer = cd.get("OBJECT")
    return cd.primitive == "SPEAK" and isinstance(answer, CD) and answer.primitive == "ANSWER" \
        and answer.get("QUESTION") == "count" and answer.get("OF") == NIL


def _named_as_described(cds: list[CD]) -> list[CD]:
    """"Carlos, kitchen. Meet. Follow him.": once a clause has described a named person
    (Carlos in the kitchen), a later act on the bare name is on that person."""
    known: dict[Filler, CD] = {}
    out = []
    for cd in cds:
        if known:
            cd = _described_in(cd, known)
        for _, v in cd.slots:
            for person in (v, v.get("ACTOR") if isinstance(v, CD) else None):
                if isinstance(person, CD) and person.primitive == "PERSON" and person.get("NAME") != NIL:
                    known[person.get("NAME")] = person
        out.append(cd)
    return out


def _described_in(cd: CD, known: dict[Filler, CD]) -> CD:
    slots = []
    changed = False
    for name, v in cd.slots:
        w = v
        if isinstance(v, str) and v in known and name != "NAME":
            w = known[v]
        elif isinstance(v, CD) and v.primitive != "PERSON" and v.primitive != "ANSWER":
            w = _described_in(v, known)  # (INSTRUMENT (PTRANS (ACTOR carlos)))
        changed = changed or w is not v
        slots.append((name, w))
    return CD(cd.primitive, tuple(slots)) if changed else cd


@dataclass
class _Ways:
    """The ways people were said to go, and the clauses that said so."""

    of: dict[Filler, tuple[str | None, str | None]] = field(default_factory=dict)
    said: list[list[Token]] = field(default_factory=list)

    def followed(self, cds: list[CD]) -> list[CD]:
        """``cds`` with each follow of a person whose way was said going that way."""
        if not self.of:
            return cds
        out = []
        for cd in cds:
            how = cd.get("INSTRUMENT")
            who = how.get("ACTOR") if isinstance(how, CD) and cd.primitive == "PTRANS" else None
            guided = cd.get("OBJECT") if cd.primitive == "PTRANS" and how == NIL else None
            if isinstance(guided, CD) and guided not in self.of and guided.primitive == "PERSON":
                guided = guided.get("NAME")
            if guided is not None and guided in self.of and cd.get("TO") == NIL:
                cd = cd.with_slot("TO", self.of[guided][1] or NIL)  # "He wants to go to R. Lead him."
            if who is not None and who in self.of:
                source, goal = self.of[who]
                if source and cd.get("FROM") == NIL:
                    cd = cd.with_slot("FROM", source)
                if goal and cd.get("TO") == NIL:
                    cd = cd.with_slot("TO", goal)
            out.append(cd)
        return out


class Language(ClauseReader):
    """Reads sentences against one vocabulary and lexicon (built once, then cheap to call)."""

    def __init__(self, vocabulary: Vocabulary, lexicon: Lexicon) -> None:
        self.vocabulary = vocabulary
        self.lexicon = lexicon
        self._telling = frozenset(name for name, verb in lexicon.verbs.items() if verb.message)
        """The verbs whose words are a message (tell, say)."""
        self._takers = frozenset(name for name, verb in lexicon.verbs.items()
                                 if any(cd.primitive == "GRASP" for f in verb.frames for cd in f.cds))
        """The verbs that can take things (take, get): their PTRANS may be said where a thing is."""
        self._said_acts = {said: name for name, verb in lexicon.verbs.items() for said in verb.says}
        self._known = frozenset(w for key in lexicon.phrases for w in key)
        self._spelt = frozenset(w for key, (kind, _) in lexicon.phrases.items() if kind not in _UNSPELT
                                for w in key if len(w) >= _SPELT and w.isalpha())
        """The words that name or do something (names, verbs, what describes), long enough to
        tell a slip of the keys from another word."""
        robot = vocabulary.entries.get("robot")
        self._robot_hands: Filler | None = robot.hands if robot is not None and robot.hands else None

    # -- step 0: words to tokens
    def tokens(self, ws: Sequence[str]) -> list[Token]:
        trie, out, i, end = self.lexicon.trie, [], 0, len(ws)
        while i < end:
            w = ws[i]
            step = trie.get(w)
            if step is None:
                if w.endswith("'s") and (step := trie.get(w[:-2])) and step[0] and step[0][0] == "entity":
                    out.append(Token(step[0][0], step[0][1], i, i + 1))  # "Emiliano's quiz": Emiliano
                else:
                    out.append(Token("sentence" if w == SENTENCE else "unknown", w, i, i + 1))
                i += 1
                continue
            best, stop, node, j = step[0], i + 1, step[1], i + 1
            while node and j < end:  # the longest phrase of the table starting at i
                step = node.get(ws[j])
                if step is None:
                    break
                j += 1
                if step[0] is not None:
                    best, stop = step[0], j
                node = step[1]
            if best is None:
                out.append(Token("unknown", w, i, i + 1))
                stop = i + 1
            else:
                out.append(Token(best[0], best[1], i, stop))
            i = stop
        return out

    def content(self, text: str) -> str:
        """The words that carry meaning, canonical: names and verbs as the lexicon names them,
        prepositions and pronouns by their kind, fillers dropped ("Robot, please come into the
        kitchen" -> "robot go goal kitchen"). ?variables stay. Scripts compare quotes this way."""
        out: list[str] = []
        for piece in _VARIABLE.split(text):
            if _VARIABLE.fullmatch(piece):
                out.append(piece)
                continue
            for t in self.tokens(normalise(piece)):
                if t.kind not in ("ignore", "clause", "sentence"):
                    out.append(t.value if t.kind in ("entity", "verb", "unknown") else t.kind)
        return " ".join(out)

    def read(self, hypothesis: str, speaker: str = "user") -> Reading:
        """The CDs of one hypothesis, in order; ``problem`` says why it makes no sense."""
        ws = normalise(hypothesis)
        if len(ws) > 2 and ws[0] in ("did", "has", "have") and ws[1] in _ANYONE:
            # "did anyone open the fridge?": the act asked about, whoever did it
            act = self.read(" ".join([ws[0], *ws[2:]]), speaker)
            return Reading(hypothesis, tuple(_anyones(cd) for cd in act.cds), act.problem, act.ignored, act.say)
        plain = _asked_outright([w for w in ws if w != SENTENCE])  # the words of a question asked outright
        asked = self._state_question(plain, speaker)
        if asked is not None:
            return Reading(hypothesis, (asked,))
        past = self._asked_of_the_past(plain, speaker)
        if past is not None:
            return Reading(hypothesis, (past,))
        outright = _asked_outright(ws)
        if outright[:1] in (["where"], ["who"]) or outright[-1:] == ["doing"]:
            ws = outright  # "could you tell me where the letters are": "where are the letters"
        toks = self._meant(ws)
        kinds = {t.kind for t in toks}
        if "unknown" in kinds and (respelt := self._respelt(ws, toks)) is not None:
            ws = respelt  # "folow william to the kichen"
            toks = self._meant(ws)
            kinds = {t.kind for t in toks}
        ignored = tuple(t.value for t in toks if t.kind == "unknown") if "unknown" in kinds else ()
        clauses, introduced = self._clauses(toks)
        listener: Filler = speaker
        for t in introduced:  # "Marcia is in the office. Answer her quiz."
            if t.kind == "described" or (t.kind == "entity" and self.vocabulary.kind(t.value) == Kind.PERSON):
                listener = self._person(t, speaker) or listener
        if "verb" not in kinds:
            # "what is a blorp?", "where is the blorp?": the robot names the word it does not know
            unnamed = (self._unknown_name(toks) or ignored[-1]) if ignored and ws[:1] in (["what"], ["where"]) else ""
            if unnamed and unnamed not in ("what", "where"):
                return _names_nothing(hypothesis, unnamed, ignored)
            return Reading(hypothesis, (), "no verb of the lexicon in it", ignored)
        rest = without_remarks(hypothesis, lambda text: self.tokens(normalise(text)), self.lexicon) if ignored else None
        if rest is not None:
            reading = self.read(rest, speaker)  # "..., my legs are not what they were": said in passing
            return Reading(hypothesis, reading.cds, reading.problem, ignored, reading.say)
        unnamed = (self._unknown_name(toks) or unknown_proper_name(hypothesis, toks)) if ignored else ""
        if unnamed:
            return _names_nothing(hypothesis, unnamed, ignored)
        cds: list[CD] = []
        last_object = next((t.value for t in reversed(introduced)
                            if t.kind == "entity" and self.vocabulary.kind(t.value) == Kind.OBJECT), None)
        asks = bool(toks) and toks[0].kind == "yes_no"
        unanswered: CD | None = None  # "find the smallest fruit ...": asked, not yet told
        negated = [c for c in clauses if _negated(c)] if "negation" in kinds else []
        if negated and len(negated) == len(clauses):
            return Reading(hypothesis, (), "it says only what not to do", ignored, "All right, I will not do that.")
        # Where people are said to go: only where a part does not start with its verb
        ways = self._ways(clauses, introduced, ws, speaker) \
            if introduced or any(part[0].kind != "verb" for part in clauses) else None
        took = False  # the last clause's verb can take things (take, get): its PTRANS may be a GRASP
        named = False  # a person was named or described: a later bare name may be that person
        alone: Refusal | None = None  # the refusal of a verb said alone, if nothing else is done
        for clause in clauses:
            if clause in negated or (ways is not None and clause in ways.said):  # "I cannot find Susan": said
                # what it names is what "them" means next ("I can't find my keys, bring them to me")
                last_object = next((t.value for t in reversed(clause) if t.kind == "entity"
                                    and self.vocabulary.kind(t.value) == Kind.OBJECT), last_object)
                continue
            if cds and self._reports(clause, cds, speaker, unanswered):
                unanswered = None
                continue
            got, problem, unanswered = self._clause_cds(clause, ws, speaker, last_object, listener, asks)
            if problem and len(clause) == 1 and len(clauses) > 1:
                alone = alone or problem  # a verb called out alone, beside a command ("Hands, hands! Get me the mayo.")
                continue
            if problem:
                return Reading(hypothesis, tuple(cds), problem.why, ignored, problem.say)
            if got and cds[-len(got):] == got:
                continue  # "Who is waving? Tell me their name.": asked once
            if got and cds and self._taken_from(cds[-1], got[0], took):
                last = cds[-1]  # "take the fork on the table and put it in the sink": it was on the table
                actor = last.get("ACTOR")
                cds[-1] = CD.of("GRASP", actor=actor, object=last.get("OBJECT"), from_=last.get("TO"),
                                to=self._hands(actor))
            took = next(t.value for t in clause if t.kind == "verb") in self._takers
            for cd in got:
                # "go to R, look there"; "find Robin and tell me her name": gone there, looked at her, once;
                # "give me the bar from the table, I want the bar": asked twice, meant once
                if cds and cds[-1].primitive == cd.primitive and _subsumes(cds[-1], cd):
                    continue
                if cds and cds[-1].primitive == cd.primitive and _subsumes(cd, cds[-1]) and cd.primitive != "SPEAK":
                    cds[-1] = cd  # "follow me robot follow me to the living room"
                    continue
                cds.append(cd.with_slot("MODE", "?") if asks else cd)
            # Whom a later "answer a quiz" or "say the time" is for: the last person named
            for t in clause:
                if t.kind == "described" or (t.kind == "entity" and self.vocabulary.kind(t.value) == Kind.PERSON):
                    listener = self._person(t, speaker) or listener
                    named = True
            for cd in got:
                # What "it" means next: the thing moved or grasped, or the thing looked for
                # ("look for the cloth and deliver it to me": ATTEND's TO).
                for obj in (cd.get("OBJECT"), cd.get("TO") if cd.primitive == "ATTEND" else None):
                    if isinstance(obj, str) and self.vocabulary.kind(obj) == Kind.OBJECT:
                        last_object = obj
                        break
        if alone is not None and not cds:
            return Reading(hypothesis, (), alone.why, ignored, alone.say)
        cds = _asked_then_done(ways.followed(cds) if ways is not None else cds)
        if len(cds) > 1:
            cds = self._looked_there(cds)
        if named and len(cds) > 1:
            cds = _named_as_described(cds)
        if "sentence" in kinds:
            cds = self._from_where_said(toks, cds)
        if ignored and not any(t.kind == "thing_deictic" and t.value != "one" for t in toks) and any(
                cd.primitive in ("ATRANS", "PTRANS", "GRASP") and cd.get("OBJECT") == NIL for cd in cds):
            # "bring me one cup of tea": the thing to bring is the word nobody here knows
            return _names_nothing(hypothesis, ignored[-1], ignored)
        if ignored and "many" in ws and any(_counts_nothing(cd) for cd in cds):
            # "how many pillows are on the couch": what is counted is the word nobody here knows
            return _names_nothing(hypothesis, next((w for w in ws[ws.index("many") + 1:] if w in ignored), ignored[0]),
                                  ignored)
        return Reading(hypothesis, tuple(cds), "", ignored)

    def _meant(self, ws: list[str]) -> list[Token]:
        """The tokens of ``ws`` as meant: slips undone, people described, passes revised."""
        toks = undo_slips(self.tokens(ws), ws, self.vocabulary)
        return revise(describe(toks, ws, self.lexicon, self.vocabulary), ws, frozenset(ws), self.vocabulary)

    def _respelt(self, ws: list[str], toks: list[Token]) -> list[str] | None:
        """``ws`` with each unknown word that is one slip of the keys (a letter left out, added,
        changed, or two swapped; not the first letter) from exactly one known word spelt as that
        word; None when there is none. Short words are left alone: "game" is no slip of "gave"."""
        out: list[str] | None = None
        for t in toks:
            w = ws[t.start]
            if t.kind == "verb" and self.lexicon.verbs[t.value].message:
                break  # "tell her the meeting starts at noon": a message says what it says
            if t.kind != "unknown" or len(w) < _SPELT or not w.isalpha() or w in self._known:
                continue
            near = {c for c in _slips(w) if c in self._spelt and c[0] == w[0]}
            if len(near) == 1:
                out = out or list(ws)
                out[t.start] = near.pop()
        return out

    def _ways(self, clauses: list[list[Token]], introduced: list[Token], ws: list[str], speaker: str) -> _Ways:
        """Where people are said to be going ("Robin is heading from the couch to the
        kitchen", "he's going to the office"): statements, not commands; a follow of that
        person goes that way."""
        ways = _Ways()
        for part in (introduced, *clauses):
            if not part or part[0].kind == "verb":  # a command starts with its verb
                continue
            verb_at = next((i for i, t in enumerate(part) if t.kind == "verb"), None)
            lead = next((i for i, t in enumerate(part) if t.kind not in ("ignore", "unknown")), 0)  # "when Robin ..."
            if verb_at is not None and (part[verb_at].value not in ("go", "walk") or verb_at <= lead):
                continue
            person = self._person(part[lead], speaker)
            if person is None or person in ("robot", speaker):
                continue
            if verb_at is not None:  # "Robin is going", "Robin goes": said of her, not told to her
                said = ws[part[lead].end:part[verb_at].end]
                if not (COPULAS.intersection(said) or _WISHING.intersection(said) or said[-1] in _PAST
                        or said[-1].endswith(("s", "ed")) or any(w.endswith("ing") for w in said)
                        or ws[part[lead].end - 1].endswith(("'s", "'re"))):  # "she's going to"
                    continue
                ways.said.append(part)
            source = goal = None
            for prep, t in zip(part, part[1:]):
                if t.kind == "entity" and self._is_place(t):
                    if prep.kind == "source":
                        source = source or t.value
                    elif prep.kind == "goal" or prep.kind == "verb":  # "going to the office"
                        goal = goal or t.value
            if source or goal:
                ways.of[person] = (source, goal)
        return ways

    def _looked_there(self, cds: list[CD]) -> list[CD]:
        """"Check the kitchen counter and tell me how many snacks are on it": a look at a
        place, before a look for something, is going there; "perform person detection in the
        bedroom, count the people lying" looks for the people in that room."""
        if not any(cd.primitive == "ATTEND" for cd in cds[:-1]):
            return cds
        out: list[CD] = []
        place: str | None = None  # the place looked at just before
        moved: dict[Filler, Filler] = {}  # the people now looked for there
        for cd in cds:
            if moved:
                cd = _replaced(cd, moved)
            to = cd.get("TO")
            if place is not None:
                if cd.primitive == "ATTEND" and isinstance(to, CD) and to.primitive == "PERSON" \
                        and to.get("AT") == NIL:
                    moved[to] = to.with_slot("AT", place)
                    out[-1] = cd.with_slot("TO", moved[to])
                    place = None
                    continue
                if cd.primitive == "ATTEND" or (cd.primitive == "PTRANS" and cd.get("OBJECT") == cd.get("ACTOR")
                                                and to in (NIL, place)):
                    actor = out[-1].get("ACTOR")
                    out[-1] = CD.of("PTRANS", actor=actor, object=actor, from_=NIL, to=place)
                    if cd.primitive == "PTRANS":
                        place = None
                        continue
            place = None
            if cd.primitive == "ATTEND" and cd.get("OBJECT") == "eyes" and isinstance(to, str) \
                    and self.vocabulary.kind(to) in PLACE_KINDS:
                place = to
            out.append(cd)
        return out

    def _from_where_said(self, toks: list[Token], cds: list[CD]) -> list[CD]:
        """"I want the apple. It's on the coffee table. Bring it to me.": a sentence without a
        verb that says where a thing is (the thing, or "it", then on/in/at a place) is where
        the acts on that thing take it from."""
        placed: dict[str, str] = {}
        thing: str | None = None
        sentence: list[Token] = []
        for t in [*toks, Token("sentence", "", 0, 0)]:
            if t.kind != "sentence":
                sentence.append(t)
                continue
            if not any(u.kind == "verb" for u in sentence):
                said = next((u.value for u in sentence if u.kind == "entity"
                             and self.vocabulary.kind(u.value) == Kind.OBJECT), thing)
                named = [u for u in sentence if u.kind != "ignore"]  # "on the coffee table": on it
                where = next((b.value for a, b in zip(named, named[1:]) if a.kind == "goal" and
                              b.kind == "entity" and self._is_place(b)), None)
                if said is not None and where is not None:
                    placed[said] = where
            for u in sentence:
                if u.kind == "entity" and self.vocabulary.kind(u.value) == Kind.OBJECT:
                    thing = u.value
            sentence = []
        if not placed:
            return cds
        out: list[CD] = []
        for cd in cds:  # the first act on the thing takes it from there; later ones move it on
            o = cd.get("OBJECT")
            if cd.primitive in ("ATRANS", "GRASP", "PTRANS") and isinstance(o, str) and o in placed:
                if cd.get("FROM") == NIL and cd.get("TO") != placed[o]:
                    cd = cd.with_slot("FROM", placed[o])
                del placed[o]
            elif cd.primitive == "ATTEND" and isinstance(o := cd.get("TO"), str) and o in placed:
                if not out or out[-1].primitive != "PTRANS":  # "Find the tictac. It's in the living room.": go there
                    out.append(CD.of("PTRANS", actor=cd.get("ACTOR"), object=cd.get("ACTOR"), from_=NIL, to=placed[o]))
                del placed[o]
            out.append(cd)
        return out

    @staticmethod
    def _taken_from(last: CD, cd: CD, took: bool) -> bool:
        """Whether ``last``, a move of a thing by a verb that takes things, was said where the
        thing is: the next CD moves the same thing somewhere else."""
        return took and last.primitive == cd.primitive == "PTRANS" and last.get("FROM") == NIL \
            and last.get("OBJECT") == cd.get("OBJECT") != NIL and last.get("TO") not in (NIL, cd.get("TO")) \
            and last.get("OBJECT") != last.get("ACTOR")

    def _unknown_name(self, toks: list[Token]) -> str:
        """An unknown word right where a name belongs: after "the", a preposition or "bring
        me" (outside the words of a message, which may say anything)."""
        verb: Verb | None = None
        for i, (a, b) in enumerate(zip(toks, toks[1:])):
            if a.kind == "verb":
                verb = self.lexicon.verbs[a.value]
            if verb is not None and verb.message:
                continue
            after = toks[i + 2] if i + 2 < len(toks) else None
            modifies = after is not None and after.kind in ("entity", "unknown", *DEICTICS) \
                and not (after.kind == "unknown" and after.value in _RELATIVES)  # "the churros, which ...": a name
            names_next = (a.kind == "ignore" and a.value in self.lexicon.determiners) or a.kind in PREPOSITIONS[:4] \
                or a.value == "one" \
                or (a.kind == "speaker" and verb is not None)  # "the ...", "to ...", "bring me ..."
            if names_next and b.kind == "unknown" and not modifies:  # "the red cup": an adjective, not a name
                return b.value
        return ""

    def _reports(self, clause: list[Token], cds: list[CD], speaker: str, unanswered: CD | None) -> bool:
        """"How many ... ? Let me know.", "... Tell the answer to the person at the desk.": a
        tell with nothing to say of its own after a question only says whom the answer is
        for (``cds``' last SPEAK gets that recipient); after a look that asked ("find the
        smallest fruit and tell me what it is") it speaks that ``unanswered`` question. True
        when the clause was that."""
        last = cds[-1]
        answered = last.primitive == "SPEAK" and isinstance(last.get("OBJECT"), CD)
        while len(clause) > 1 and clause[0].kind == "robot":  # "You tell me."
            clause = clause[1:]
        if answered and clause[0].kind == "verb" and self.lexicon.verbs[clause[0].value].asks \
                and all(t.kind in ("speaker", "for", "robot", "thing_deictic") or t.value == "em" for t in clause[1:]):
            return True  # "How many sweets on the table? You count (and tell me)."
        if answered and clause[0].kind == "verb" and clause[0].value == "look" \
                and all(t.kind in ("speaker", "for") for t in clause[1:]):
            return True  # "What is the thinnest object on the shelf? Would you check for me?"
        if not (clause[0].kind == "verb" and clause[0].value == "tell" and (answered or unanswered is not None)):
            return False
        rest = [t for t in clause[1:] if not (t.kind == "unknown" and t.value in _SAID_BACK)]
        people = [t for t in rest if self._names_person(t, speaker)]
        if len(people) > 1 or any(t.kind not in ("speaker", "goal", "thing_deictic", "described", "entity",
                                                 "person_deictic") and t.value != "answer" for t in rest):
            return False
        if not answered and unanswered is not None:
            last = CD.of("SPEAK", actor="robot", object=unanswered, to=speaker)
            cds.append(last)
        who = self._person(people[0], speaker) if people and people[0].kind != "speaker" else None
        if who is not None:
            cds[-1] = last.with_slot("TO", who)
        return True

    def _clauses(self, toks: list[Token]) -> tuple[list[list[Token]], list[Token]]:
        """Split at "and then"... and at the end of a sentence; a part with no verb of its own
        shares the previous verb ("bring the milk and the eggs"), unless it is a sentence of
        its own, which only introduces what later ones refer to ("There is a lady in the
        kitchen. Find her."; returned: its words, for "it" and "her"). A second verb
        starts a clause of its own too, since recognisers give no commas ("go to the table
        look for the cloth and deliver it"), except after tell/say, whose words up to the next
        "and" are the message; "go meet Robin" is one act."""
        parts: list[tuple[bool, list[Token]]] = [(True, [])]
        asked = False  # the tell/say clause so far holds a question ("tell them the time"): it is complete
        first: Token | None = None  # the current part's verb
        for t in toks:
            kind = t.kind
            if kind in ("clause", "sentence"):
                parts.append((kind == "sentence", []))
                asked, first = False, None
            elif kind != "ignore":
                part = parts[-1][1]
                if kind == "verb" and first is not None and len(part) == 2 and part[0] is first \
                        and first.value == "go" and part[1].kind == "goal" and part[1].value == "to":
                    part.pop()  # "go to find Marcia": go and find her
                if first is not None and first.value == "stop" and kind != "ignore":
                    continue  # "stop following me": what follows names what is called off
                if kind == "verb" and first is not None and first is part[-1] and (
                        first.value == "go" or (first.value == "look" and (t.value in ("describe", "tell")
                                                                           or self.lexicon.verbs[t.value].asks))):
                    part.pop()  # "go meet Robin", "check which is the smallest": the second verb says what
                    first = None
                if kind == "verb" and first is not None and t.value == first.value \
                        and all(u.kind in ("speaker", "for", "robot") for u in part[part.index(first) + 1:]):
                    continue  # "count for me how many snacks": one count
                if kind == "verb" and first is not None and (not self.lexicon.verbs[first.value].message
                                                             or (asked and t.value != "describe")):
                    negated: list[Token] = []  # "put it in, don't put it anywhere else": the next verb's
                    while part and part[-1].kind == "negation":
                        negated.insert(0, part.pop())
                    parts.append((False, negated))
                    asked, first = False, None
                if kind == "verb" and first is None:
                    first = t
                asked = asked or kind in ("talk", "info", "compare")
                parts[-1][1].append(t)
        if any(part and part[0].value in self._telling for _, part in parts):
            parts = [split for starts, part in parts for split in self._asked_of(starts, part)]
        merged: list[list[Token]] = []
        introduced: list[Token] = []
        for starts_sentence, part in parts:
            if not part:
                continue
            if not any(t.kind == "verb" for t in part):
                if merged and not starts_sentence:
                    merged[-1].extend(part)
                else:
                    introduced.extend(part)
                continue
            merged.append(part)
        return merged, introduced

    def _asked_of(self, starts: bool, part: list[Token]) -> list[tuple[bool, list[Token]]]:
        """"tell Mateo how many people are in the garage": count them, then tell Mateo (a
        question after tell PERSON is asked, not quoted)."""
        if not part or part[0].kind != "verb" or not self.lexicon.verbs[part[0].value].message:
            return [(starts, part)]
        j = next((k for k, t in enumerate(part) if k and t.kind == "verb"), None)
        if j is None or not self.lexicon.verbs[part[j].value].asks \
                or not all(self._names_person(t, "user") or t.kind == "goal" for t in part[1:j]):
            return [(starts, part)]
        return [(starts, part[j:]), (False, part[:j])]

    # -- questions about how things are
    def _state_question(self, words: list[str], speaker: str) -> CD | None:
        """Questions of a shape no verb frame reads: "is the fridge open?" (a door's state),
        "what is on the table?" (what a place holds), "what is that?" (a thing shown), "where
        are you?" (the robot). ``words``: the question asked outright, no sentence marks."""
        while len(words) > 2 and words[-1] in _AFTERWORDS:
            words = words[:-1]  # "is the cupboard open now?"
        if len(words) < 2 or words[0] not in _ASKING:
            return None
        if words[0] in ("does", "do", "did") and len(words) >= 3:  # "does the father have the keys?"
            toks = [t for t in self.tokens(words[1:]) if t.kind not in ("ignore", "sentence")]
            if len(toks) == 3 and toks[1].kind in ("verb", "yes_no") and _HAVE.intersection(words) \
                    and toks[2].kind == "entity":
                owner = self._asker(toks[0], speaker)
                if owner is not None:
                    return CD.of("POSSESS", object=owner, value=toks[2].value, mode="?")
            return None
        if words[0] in ("what", "what's", "whats") and words[-1] in ("holding", "carrying", "having") \
                or words[-2:] == ["up", "to"]:
            toks = [t for t in self.tokens(words[1:-2 if words[-1] == "to" else -1]) if t.kind not in ("ignore",)]
            who = self._asker(toks[0], speaker) if len(toks) == 1 else None
            if who is not None:
                return CD.of("DOING" if words[-1] == "to" else "POSSESS", **(
                    {"actor": who, "script": "?", "step": "?"} if words[-1] == "to" else {"object": who, "value": "?"}))
            return None
        toks = [t for t in self.tokens(words[1:]) if t.kind not in ("ignore", "sentence")]
        kinds = [t.kind for t in toks]
        when = {"time": "past"} if words[0] in ("was", "were") else {}  # "was the fridge open?"
        if words[0] in _STATE_ASKS and words[-1] in _DOOR_STATES and kinds[:1] == ["entity"] and len(toks) == 2:
            return CD.of("STATE", object=toks[0].value, value=_DOOR_STATES[words[-1]], mode="?", **when)
        if words[0] in _STATE_ASKS and len(kinds) == 3 and kinds[0] == kinds[2] == "entity" \
                and kinds[1] in ("goal", "transparent") and self.vocabulary.kind(toks[2].value) in PLACE_KINDS:
            # "is the milk in the fridge?"
            return CD.of("LOC", object=toks[0].value, at=toks[2].value, mode="?", **when)
        if words[:2] in (["is", "there"], ["are", "there"]) and len(toks) == 4 and toks[1].kind == "thing_deictic" \
                and toks[2].kind in ("goal", "transparent") and toks[3].kind == "entity" \
                and self.vocabulary.kind(toks[3].value) in PLACE_KINDS:
            return CD.of("LOC", object="?", at=toks[3].value)  # "is there anything on the table?"
        if words[0] in ("what", "what's", "whats") and len(toks) == 2 and toks[0].kind in ("goal", "transparent") \
                and toks[0].value in ("on", "in", "inside", "at") and toks[1].kind == "entity" \
                and self.vocabulary.kind(toks[1].value) in PLACE_KINDS:
            return CD.of("LOC", object="?", at=toks[1].value)
        if words[0] in ("what", "what's", "whats") and kinds == ["thing_deictic"]:
            return CD.of("ISA", object=NIL, value="?")
        if words[0] == "where" and words[1] in ("was", "were") and toks and toks[0].kind == "entity" \
                and (all(t.value in _BEFORE for t in toks[1:]) or toks[1].value.startswith("before")) \
                and self.vocabulary.kind(toks[0].value) == Kind.OBJECT:  # "... before you brought it?": asked
            return CD.of("LOC", object=toks[0].value, at="?", time="past")  # "where was the newspaper before?"
        if words[0] in ("where", "where's") and (kinds == ["robot"] or words[1:] in (["is", "the", "robot"],)):
            return CD.of("LOC", object="robot", at="?")
        return None

    def _asked_of_the_past(self, words: list[str], speaker: str) -> CD | None:
        """"What did the mother take out of the fridge?", "where did you put the newspaper?":
        the act asked about, read as "did the mother take it out of the fridge?", with the
        thing (what) or the place (where) asked: ``?`` in its slot."""
        if len(words) < 4 or words[0] not in ("what", "where") or words[1] not in ("did", "has", "have"):
            return None
        toks = self.tokens(words[2:])
        verb = next((t for t in toks if t.kind == "verb"), None)
        if verb is None:
            return None
        rest = words[2:]
        said = rest[:verb.end] + ["it"] + rest[verb.end:] if words[0] == "what" else rest + ["there"]
        reading = self.read(" ".join(["did", *said]), speaker)
        if len(reading.cds) != 1:
            return None
        cd = reading.cds[0]
        slot = next((s for s in (("OBJECT", "TO") if words[0] == "what" else ("TO",)) if cd.get(s) == NIL), None)
        return cd.with_slot(slot, "?") if slot is not None else None

    def _asker(self, t: Token, speaker: str) -> str | None:
        """A person or the robot a question is about ("you", "I", "the father"); None for anything else."""
        if t.kind == "robot":
            return "robot"
        if t.kind == "speaker":
            return speaker
        if t.kind == "entity" and self.vocabulary.kind(t.value) == Kind.PERSON:
            return t.value
        return None

    # -- what is no command
    def social(self, hypothesis: str) -> str | None:
        """The robot's reply to words said to be kind ("thank you": "You are welcome."), when
        that is all the hypothesis says; None otherwise."""
        ws = [w for w in normalise(hypothesis) if w not in (SENTENCE, "please")
              and self.vocabulary.kind(w) != Kind.ROBOT]
        return self.lexicon.social.get(tuple(ws))

    def fragment(self, hypothesis: str) -> Fragment | None:
        """The hypothesis as an answer to "which one?": one thing named, or a deictic word
        alone; None when it is anything else."""
        toks = [t for t in self.tokens(normalise(hypothesis)) if t.kind not in _FRAGMENT_FILLERS]
        if len(toks) != 1:
            return None
        t = toks[0]
        if t.kind == "entity":
            return Fragment(t.value)
        return Fragment(None) if t.kind in ("thing_deictic", "place_deictic") else None

    def names(self, text: str) -> set[str]:
        """The things, places and people words name ("for the bread" -> {bread})."""
        return {t.value for t in self.tokens(normalise(text)) if t.kind == "entity"}

    def deixis(self, hypothesis: str) -> str:
        """How the words point at a thing: "this" (at hand: "take this to the kitchen"),
        "that" (shown), "it" (said before), or "" (no such word)."""
        words = [t.value for t in self.tokens(normalise(hypothesis)) if t.kind == "thing_deictic"]
        if any(w in PROXIMAL for w in words):
            return "this"
        if any(w in DISTAL for w in words):
            return "that"
        return "it" if words else ""

    # -- N-best
    def choose(self, hypotheses: Iterable[str], speaker: str = "user",
               accept: Callable[[Reading], str | Refusal | Unlikely] | None = None) -> Choice:
        """The first hypothesis that makes sense (and that ``accept`` finds no fault with:
        it returns "" or the reason it rejects, e.g. the world's). One that ``accept`` finds
        only :class:`Unlikely` (a script's context) is passed over for a later one that fits,
        and kept when none does."""
        readings: list[Reading] = []
        verdicts: list[str] = []
        chosen: Reading | None = None
        fallback: int | None = None  # the first reading only unlikely
        for h in hypotheses:
            r = self.read(h, speaker)
            readings.append(r)
            if chosen is not None:
                verdicts.append("not needed: an earlier hypothesis was kept")
                continue
            reason = r.problem or (accept(r) if accept else "")
            if isinstance(reason, Unlikely):
                fallback = len(verdicts) if fallback is None else fallback
                verdicts.append(f"passed over: {reason.why}")
                continue
            if isinstance(reason, Refusal):
                r = Reading(r.hypothesis, r.cds, r.problem, r.ignored, reason.say)
                readings[-1] = r
                reason = reason.why
            if reason:
                verdicts.append(f"rejected: {reason}")
            else:
                verdicts.append("kept: " + ("it makes sense" if accept is None else "it fits the context"))
                chosen = r
        if chosen is None and fallback is not None:
            chosen = readings[fallback]
            verdicts[fallback] = f"kept: no hypothesis fits the context better ({verdicts[fallback]})"
        cds = chosen.cds if chosen else (self.repeat_request(speaker, readings),)
        return Choice(chosen, tuple(readings), tuple(verdicts), cds)

    def repeat_request(self, speaker: str, readings: Sequence[Reading] = ()) -> CD:
        """What the robot says when no hypothesis is kept: the real reason when every
        hypothesis failed for the same one ("Sorry, I do not know what "pizza" is."),
        otherwise a request to repeat (the recogniser may have misheard)."""
        reasons = {r.say for r in readings}
        said = reasons.pop() if len(reasons) == 1 else ""
        return CD.of("SPEAK", actor="robot", object=Quote(said or self.lexicon.repeat), to=speaker)


def scene_folder(scene: str | Path) -> Path:
    """The folder of a scene given by name (under scenes/) or, from a user, by path (an
    imported arena anywhere); a path must be a folder holding a vocabulary.toml."""
    if isinstance(scene, Path) or "/" in scene or scene in (".", ".."):
        folder = Path(scene)
        if not (folder / "vocabulary.toml").is_file():
            raise VirbotError(f"no vocabulary.toml in {display(folder)} (a scene folder, e.g. "
                              "one written by `virbot import-arena`)")
        return folder
    return scene_dir(scene)


def lexicon_file(folder: Path) -> Path:
    """The scene's own lexicon.toml if it has one, else the lexicon every scene shares:
    the lexicon is English, the vocabulary is the house."""
    own = folder / "lexicon.toml"
    return own if own.is_file() else data_path("scenes", "lexicon.toml")


def load_language(scene: str | Path = "kitchen", extra_vocabulary: Path | None = None) -> Language:
    """The language of a scene (its vocabulary and lexicon), read from its files on every
    call: whoever reads many sentences keeps the Language (a House does)."""
    folder = scene_folder(scene)
    vocabulary = load_vocabulary(folder / "vocabulary.toml")
    if extra_vocabulary is not None:
        vocabulary = vocabulary.merged(load_vocabulary(extra_vocabulary))
    return Language(vocabulary, load_lexicon(vocabulary, lexicon_file(folder)))
