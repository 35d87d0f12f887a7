"""People picked out by what they look like, and the words a question asks with.

GPSR commands rarely name people: "the person raising their left arm in the office", "a
sitting person", "Robin at the desk", "someone wearing a red shirt". Before a sentence is
split into clauses, each such phrase becomes one token holding its description,
``(PERSON (GESTURE raising-left-arm) (AT office))`` (docs/gpsr.md), so a verb's frame sees a
person like any other, and a later her/him/them means the same description again. A person
word with nothing said about them stays deictic (NIL, for pointing to fill), as before.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from ..core.cd import CD, Filler
from ..core.vocabulary import PLACE_KINDS, Kind, Role, Vocabulary
from .lexicon import Lexicon
from .tokens import Token

SLOTS = ("NAME", "GESTURE", "POSE", "COLOUR", "GARMENT", "AT")
_CONNECT = frozenset({"is", "are", "who", "who is", "who are", "who's", "that", "that is", "which", "which is",
                      "they", "they're", "that are"})  # "how many persons they are standing"
"""Words between a person and what is said of them ("the person who is waving")."""
_NAMED_AT = frozenset({"in", "at", "on", "by", "near", "next to", "beside", "inna"})
"""After a name or a pronoun only these say where the person is: "follow Robin to the
kitchen" says where to, "Robin in the kitchen" where Robin is; after "who is" any does
("give it to Emma, who's sitting on the couch")."""
_RELATIVE = frozenset({"who", "who is", "who's", "who are", "that is", "which is"})
PRONOUNS = frozenset({"her", "him", "them", "they", "she", "he", "she's", "he's", "they're", "that guy", "that man",
                      "that lady", "that woman", "this guy", "the same person", "the same guy", "the same lady",
                      "the same man", "the same woman", "this person", "that person", "the one i mentioned",
                      "the one i told you about", "the target", "the same one"})
_POSSESSIVES = frozenset({"their", "his", "her"})
COPULAS = frozenset({"is", "are", "was", "were", "be", "am", "'s"})
"""The words that say what someone or something is ("she is in the kitchen", "it's on the desk")."""
_PREDICATED = frozenset({"he's", "she's", "they're"})
_QUESTION_OPENERS = frozenset({"what", "which", "what's", "whats", "which one"})
_PLAIN = frozenset({"ignore", "goal", "source", "transparent", "with", "for", "speaker", "robot", "place_deictic",
                    "negation", "compare", "info", "talk", "correction", "hesitation", "yes_no", "verb", "clause",
                    "sentence", "prior", "later"})
"""Kinds of token that never start a person or a question (verbs but "who")."""


@dataclass
class _Memory:
    """What her/him/them can mean so far: the last person said and where, the last object."""

    person: Token | None = None
    person_at: int = -1
    object_at: int = -1
    went: Token | None = None
    """The last place the robot was told to go to: what a later "there" means."""
    said_of: list[tuple[Token, Token]] = field(default_factory=list)
    """(a person, the same person as "he's in the study" goes on to describe them)."""
    previous: Token | None = None
    """The person said before ``person``."""
    addressed: Token | None = None
    """The person this clause tells something ("tell Kevin whether they are sitting"): a
    they/he/she after them is someone else, the person said before."""

    def said(self, person: Token, at: int, addressed: bool) -> None:
        if self.person is not None and not _same(person, self.person):
            self.previous = self.person
        self.person, self.person_at = person, at
        self.addressed = person if addressed else None

    def antecedent(self) -> Token | None:
        if self.addressed is not None and self.addressed is self.person and self.previous is not None:
            return self.previous
        return self.person


def describe(toks: Sequence[Token], ws: Sequence[str], lexicon: Lexicon, vocabulary: Vocabulary) -> list[Token]:
    """``toks`` with each described person as one ``described`` token (its ``cd`` the
    description), pronouns for a person said earlier replaced by that person, "the biggest
    object" read as any object, and "what is the lightest ..." given the verb that asks."""
    out: list[Token] = []
    memory = _Memory()
    toks = _there(toks, ws, vocabulary, memory)
    i, n = 0, len(toks)
    while i < n:
        t = toks[i]
        kind = t.kind
        if kind == "entity" and vocabulary.kind(t.value) == Kind.OBJECT:  # a thing: starts nothing either
            memory.object_at = len(out)
            out.append(t)
            i += 1
            continue
        if kind in _PLAIN and t.value not in _POSSESSIVES and not (kind == "verb" and t.value == "who"):
            if kind == "clause" or kind == "sentence":
                memory.addressed = None
            out.append(t)  # most words start nothing here
            i += 1
            continue
        if (t.value in _POSSESSIVES and memory.person is not None and i + 1 < len(toks)
                and toks[i + 1].kind == "info"):  # "tell me their name": the name of that person
            base = memory.antecedent()
            assert base is not None
            out += [toks[i + 1], base._replace(start=t.start, end=t.end)]
            i += 2
            continue
        nxt = toks[i + 1] if i + 1 < len(toks) else None
        if nxt is not None and ((t.kind in ("person_deictic", "unknown") and _said(t, ws) in lexicon.describe.heads
                                 and _is_named(nxt, vocabulary))  # "my friend Noah": Noah
                                or (t.value == "one" and (nxt.kind == "entity"  # "one coke": a coke
                                                          or _said(nxt, ws) in lexicon.describe.heads))):
            i += 1
            continue
        asked = _who_is(toks, ws, i, lexicon, vocabulary) if kind == "verb" else None
        if asked is not None:  # "Who is waving in the kitchen?": tell me the name of the person waving there
            person, i = asked
            out += [Token("verb", "tell", t.start, t.end), Token("info", "name", t.start, t.end), person]
            memory.said(person, len(out) - 1, False)
            continue
        counting = bool(out) and out[-1].kind == "verb" and lexicon.verbs[out[-1].value].asks == "count"
        got = _person(toks, ws, i, lexicon, vocabulary, memory, counting) \
            if _may_start_person(t, vocabulary, lexicon) else None
        if got is None:
            if t.kind == "entity" and vocabulary.role(t.value) == Role.OBJECT:
                memory.object_at = len(out)
            out.append(_question_word(toks, i, lexicon, out) if kind in ("unknown", "thing_deictic") else t)
            i += 1
            continue
        token, i = got
        if token.kind == "described" or _is_named(token, vocabulary):
            tells = bool(out) and out[-1].kind == "verb" and lexicon.verbs[out[-1].value].message
            memory.said(token, len(out), tells)
        out.append(token)
    for base, described in memory.said_of:  # "Answer Emiliano's quiz. He's in the study."
        if any(_same(t, base) for t in out):  # and "he's in the study" is no one else to speak to
            out = [described._replace(start=t.start, end=t.end) if _same(t, base) else t
                   for t in out if t is not described]
    said = {t.kind for t in out}
    if out and "verb" not in said:
        at = 0  # after whom the speaker calls: "Young man, what time is it?" asks the robot
        while at < len(out) - 1 and out[at].kind in ("person_deictic", "robot", "ignore"):
            at += 1
        if any(t.kind in ("compare", "info") for t in out) and "describe" in lexicon.verbs:
            out.insert(at, Token("verb", "describe", out[at].start, out[at].start))  # "Heaviest tool on the rack?"
        elif any(t.kind == "talk" for t in out) and "tell" in lexicon.verbs:  # "What time is it?": tell me
            out.insert(at, Token("verb", "tell", out[at].start, out[at].start))
        elif any(t.kind == "entity" and vocabulary.role(t.value) == Role.OBJECT for t in out) \
                and not any(t.value in COPULAS for t in out) and "bring" in lexicon.verbs:
            # "The cola from the cabinet, please.": bring it ("the food is ready" says something);
            # "Bowl. Dishwasher to dinner table.": moved from one place to the other (go's move)
            named = [t for t in out if t.kind != "ignore" and t.kind != "sentence"]
            places = [k for k, t in enumerate(named) if t.kind == "entity" and vocabulary.kind(t.value) in PLACE_KINDS]
            moved = "go" in lexicon.verbs and any(  # from A to B; or A to B
                k and named[k - 1].kind == "goal" and (any(t.kind == "source" for t in named[:k - 1])
                                                       or (k - 2 in places and named[k - 1].value == "to"))
                for k in places)
            out.insert(0, Token("verb", "go" if moved else "bring", out[0].start, out[0].start))
        elif [t.kind for t in out if t.kind not in ("ignore", "sentence")] == ["entity"] \
                and vocabulary.kind(next(t.value for t in out if t.kind == "entity")) in PLACE_KINDS \
                and "go" in lexicon.verbs:
            out.insert(0, Token("verb", "go", out[0].start, out[0].start))  # "Kitchen. Now.": go there
    elif ("info" in said or "compare" in said) and "describe" in lexicon.verbs:
        out = _questions_without_verb(_looks_that_ask(out))
    if "called" in ws:
        out = _called(out, ws)
    return _let_know(out, ws) if _LETTING.intersection(ws) else out


def _called(toks: list[Token], ws: Sequence[str]) -> list[Token]:
    """"tell me what the person at the piano is called", "how the man at the desk is called":
    their name is asked (the name list's "what is called" said around the person)."""
    out = list(toks)
    for k in range(len(out) - 4, -1, -1):
        if k + 4 > len(out):
            continue  # just replaced after it
        a, person, be, called = out[k:k + 4]
        if ws[a.start] in ("what", "how") and person.kind == "described" and ws[be.start] in COPULAS \
                and ws[called.start] == "called" and called.end == called.start + 1:
            out[k:k + 4] = [Token("info", "name", a.start, a.end), person]
    return out


def _questions_without_verb(toks: list[Token]) -> list[Token]:
    """"Is the person by the lamp sitting or standing? Tell me.": a sentence that asks with
    no verb of its own describes (the tell after it says to whom)."""
    out: list[Token] = []
    start = 0
    for end in [*(k for k, t in enumerate(toks) if t.kind == "sentence"), len(toks)]:
        sentence = toks[start:end]
        if sentence and not any(t.kind == "verb" for t in sentence) and any(t.kind in ("info", "compare")
                                                                            for t in sentence) \
                and not all(t.kind in ("info", "ignore") for t in sentence):  # "Who's waving? Name!": asked
            sentence = [Token("verb", "describe", sentence[0].start, sentence[0].start), *sentence]
        out += sentence + toks[end:end + 1]
        start = end + 1
    return out


def _looks_that_ask(toks: list[Token]) -> list[Token]:
    """"Can you check whether the person at the desk is sitting or standing?": a look whose
    clause asks (a pose, a name, the lightest) and has no other verb describes."""
    out, start = list(toks), 0
    for end in [*(k for k, t in enumerate(toks) if t.kind in ("clause", "sentence")), len(toks)]:
        verbs = [k for k in range(start, end) if toks[k].kind == "verb"]
        if len(verbs) == 1 and toks[verbs[0]].value == "look" \
                and any(toks[k].kind in ("info", "compare") for k in range(start, end)):
            out[verbs[0]] = toks[verbs[0]]._replace(value="describe")
        start = end + 1
    return out


def _who_is(toks: Sequence[Token], ws: Sequence[str], i: int, lexicon: Lexicon,
            vocabulary: Vocabulary) -> tuple[Token, int] | None:
    """"who is waving", "who's sitting on the sofa": the person so described and the index
    after; None for any other "who" ("who is in the kitchen" asks the world model)."""
    t = toks[i]
    if t.kind != "verb" or t.value != "who":
        return None
    j = i + 1  # "who's the one waving": past the word for a person
    while j < len(toks) and (toks[j].kind == "ignore" or _said(toks[j], ws) in lexicon.describe.heads):
        j += 1
    if j >= len(toks) or toks[j].kind not in ("gesture", "pose"):
        return None
    slots: dict[str, Filler] = {}
    k = _modifiers(toks, ws, j, lexicon, vocabulary, slots, named=False)
    cd = CD("PERSON", tuple([(s, slots[s]) for s in SLOTS if s in slots]))
    return Token("described", "person", toks[j].start, toks[k - 1].end, cd), k


def _same(t: Token, person: Token) -> bool:
    """Whether ``t`` names ``person`` the same way (the same name, or the same description)."""
    return t.kind == person.kind and (t.cd == person.cd if t.kind == "described" else t.value == person.value)


_LETTING = frozenset({"let", "show", "shows", "showing"})
"""The words :func:`_let_know` reads verbs around their person by."""


def _let_know(toks: list[Token], ws: Sequence[str]) -> list[Token]:
    """Verbs said around their person: "let Juliana know ..." tells Juliana (the message
    starts after "know"); "show William the way to the hallway" guides him there."""
    for i, t in enumerate(toks[:-2]):
        if t.value not in ("let", "show", "point"):
            continue
        person = toks[i + 1]
        j = next((k for k in range(i + 2, len(toks)) if toks[k].kind != "ignore"), None)
        if person.kind not in ("described", "entity") or j is None or toks[j].kind != "unknown":
            continue
        if t.kind == "unknown" and t.value == "let" and toks[j].value == "know":
            return [*toks[:i], Token("verb", "tell", t.start, t.end), person._replace(end=toks[j].end), *toks[j + 1:]]
        if t.kind == "verb" and ws[t.start] in ("show", "shows", "showing") and toks[j].value == "way":
            return [*toks[:i], Token("verb", "guide", t.start, t.end), person, *toks[j + 1:]]
    return toks


def _there(toks: Sequence[Token], ws: Sequence[str], vocabulary: Vocabulary, memory: _Memory) -> list[Token]:
    """"Go to the kitchen and look for a drink there": there is the kitchen, as is an "it" after
    a preposition ("go to the desk, count the fruits on it"). Only a place the
    robot was sent to: in "take the milk from the fridge and put it there" the user points."""
    kinds = {t.kind for t in toks}
    if "place_deictic" not in kinds and ("thing_deictic" not in kinds or not any(t.value == "go" for t in toks)):
        return list(toks)
    out: list[Token] = []
    going = False
    for t in toks:
        if t.kind == "verb":
            going = t.value == "go"
        elif going and t.kind == "entity" and vocabulary.kind(t.value) in PLACE_KINDS:
            memory.went = t
        elif memory.went is not None and (
                (t.kind == "place_deictic" and _said(t, ws) == "there")
                or (t.kind == "thing_deictic" and _said(t, ws) == "it" and out
                    and out[-1].kind in ("goal", "source"))):  # "go to the desk, count the fruits on it"
            if not out or out[-1].kind in ("verb", "clause", "sentence"):  # "find there the person": where
                out.append(Token("goal", "in", t.start, t.start))
            t = memory.went._replace(start=t.start, end=t.end)
        out.append(t)
    return out


def _may_start_person(t: Token, vocabulary: Vocabulary, lexicon: Lexicon) -> bool:
    """Whether a person phrase can start at ``t`` (most words are quickly ruled out). A word
    list's token has its words as value."""
    kind = t.kind
    if kind == "entity":
        return vocabulary.kind(t.value) == Kind.PERSON
    return kind in ("gesture", "pose", "person_deictic") or (kind in ("thing_deictic", "unknown") and (
        t.value in PRONOUNS or t.value == "one" or t.value in lexicon.describe.heads))


def _is_named(t: Token, vocabulary: Vocabulary) -> bool:
    return t.kind == "entity" and vocabulary.kind(t.value) == Kind.PERSON


def _said(t: Token, ws: Sequence[str]) -> str:
    return " ".join(ws[t.start:t.end])


def _question_word(toks: Sequence[Token], i: int, lexicon: Lexicon, out: list[Token]) -> Token:
    """Any object after a comparison ("the biggest object"); the asking verb for "what is
    the lightest drink", "which is the heaviest" (what and which are no verbs otherwise)."""
    t = toks[i]
    if t.kind not in ("unknown", "thing_deictic"):
        return t
    said = next((u for u in reversed(out) if u.kind != "ignore"), None)  # "the thinnest wee thing"
    if said is not None and said.kind == "compare" and t.value == "one":  # "the biggest one": of what was said
        return Token("ignore", "one", t.start, t.end)
    if said is not None and t.value in lexicon.describe.any_object and (
            said.kind == "compare" or (said.kind == "verb" and lexicon.verbs[said.value].asks)):
        return Token("any_object", "object", t.start, t.end)  # "the biggest object", "how many objects"
    if t.value in _QUESTION_OPENERS and "describe" in lexicon.verbs:
        for u in toks[i + 1:]:  # "which snack on the desk is the lightest"
            if u.kind in ("compare", "info"):
                return Token("verb", "describe", t.start, t.end)
            if u.kind in ("verb", "clause", "sentence"):
                break
    return t


def _person(toks: Sequence[Token], ws: Sequence[str], i: int, lexicon: Lexicon, vocabulary: Vocabulary,
            memory: _Memory, counting: bool = False) -> tuple[Token, int] | None:
    """The person phrase starting at ``i`` as one token and the index after it, or None.
    Counted, a gesture or pose alone is people ("how many standing in the garage")."""
    slots: dict[str, Filler] = {}
    k = i
    while k < len(toks) and toks[k].kind in ("gesture", "pose"):  # "the waving person"
        slots[toks[k].kind.upper()] = toks[k].value
        k += 1
    head = _head(toks, ws, k, lexicon, vocabulary, memory, bool(slots))
    if head is None and counting and slots:
        head = "noun", k
    if head is None:
        return None
    kind, k = head
    if kind == "name":
        slots = {"NAME": toks[k - 1].value, **slots}
    predicated = kind == "pronoun" and ws[toks[k - 1].start] in _PREDICATED  # "he's on the hammock"
    k = _modifiers(toks, ws, k, lexicon, vocabulary, slots, named=kind in ("name", "pronoun") and not predicated)
    t = toks[i]
    if kind == "pronoun":
        base = memory.antecedent()
        assert base is not None
        if not slots:
            return base._replace(start=t.start, end=toks[k - 1].end), k
        cd = base.cd if base.cd is not None else CD.of("PERSON", name=base.value)
        for slot, value in slots.items():
            cd = cd.with_slot(slot, value)
        token = Token("described", "person", t.start, toks[k - 1].end, _ordered(cd))
        if ws[t.start] in _PREDICATED or (i + 1 < len(toks) and toks[i + 1].value in COPULAS):
            memory.said_of.append((base, token))  # "he's in the study": so he is, all along
        return token, k
    if kind == "name" and len(slots) == 1:
        return toks[i], k  # a name alone is the name
    if not slots:
        return None  # "the person", "someone": deictic, for pointing to fill
    cd = CD("PERSON", tuple([(s, slots[s]) for s in SLOTS if s in slots]))
    token = Token("described", "person", t.start, toks[k - 1].end, cd)
    if kind == "name" and i + 1 < len(toks) and toks[i + 1].value in COPULAS:
        memory.said_of.append((toks[i], token))  # "Aline is next to the bedside table. Greet Aline.": so she is
    return token, k


def _ordered(cd: CD) -> CD:
    return CD("PERSON", tuple((s, cd.get(s)) for s in SLOTS if cd.get(s) != "NIL"))


def _head(toks: Sequence[Token], ws: Sequence[str], k: int, lexicon: Lexicon, vocabulary: Vocabulary,
          memory: _Memory, premodified: bool) -> tuple[str, int] | None:
    """(what heads the phrase: noun, name or pronoun; the index after it)."""
    if premodified and k > 0 and ws[toks[k - 1].end - 1] in lexicon.describe.heads:
        return "noun", k  # the phrase "waving person" held its own head
    if k >= len(toks):
        return None
    t = toks[k]
    said = _said(t, ws)
    if t.kind in ("person_deictic", "thing_deictic", "unknown") and said in lexicon.describe.heads:
        return "noun", k + 1
    if premodified:
        return None
    if _is_named(t, vocabulary):
        return "name", k + 1
    if said in PRONOUNS and memory.person is not None:
        if said in ("them", "they") and memory.object_at > memory.person_at:
            return None  # "take the drinks and bring them to me": the drinks
        return "pronoun", k + 1
    return None


def _modifiers(toks: Sequence[Token], ws: Sequence[str], k: int, lexicon: Lexicon, vocabulary: Vocabulary,
               slots: dict[str, Filler], named: bool) -> int:
    """Fill ``slots`` from what follows the head (gesture, pose, clothing, where); the index
    after the last word used."""
    d = lexicon.describe
    while k < len(toks):
        j = k
        while j < len(toks) and (_said(toks[j], ws) in _CONNECT or toks[j].kind == "ignore" or (
                toks[j].kind == "unknown" and j > k and ws[toks[j].start].endswith("ing")
                and _said(toks[j - 1], ws) in COPULAS) or (  # "she is resting in the bedroom"
                toks[j].kind in _HEADED and _said(toks[j], ws) in d.heads and _predicates(toks, ws, j))):
            # ("she's the one on the couch": the head names the one said before)
            named = named and _said(toks[j], ws) not in _RELATIVE and _said(toks[j], ws) not in COPULAS
            j += 1
        if j >= len(toks):
            break
        u = toks[j]
        said = _said(u, ws)
        if u.kind in ("gesture", "pose") and u.kind.upper() not in slots:
            slots[u.kind.upper()] = u.value
            k = j + 1
            continue
        if (u.kind == "wearing" or said in d.wearing) and "GARMENT" not in slots:
            end = _clothing(toks, ws, j + 1, lexicon, slots)
            if end:
                k = end
                continue
        if "GARMENT" not in slots and (u.kind == "garment" or said in d.colours):  # "who a red jacket wears"
            worn: dict[str, Filler] = {}
            end = _clothing(toks, ws, j, lexicon, worn)
            if end and "GARMENT" in worn and end < len(toks) and (
                    toks[end].kind == "wearing" or _said(toks[end], ws) in d.wearing):
                slots.update(worn)
                k = end + 1
                continue
        if said == "there" and u.kind == "entity" and "AT" not in slots:  # "waving there"
            slots["AT"] = u.value
            k = j + 1
            continue
        if said in d.at and (not named or said in _NAMED_AT):
            m = j + 1
            while m < len(toks) and toks[m].kind == "ignore":
                m += 1
            if m < len(toks) and toks[m].kind == "entity" and vocabulary.kind(toks[m].value) in PLACE_KINDS:
                slots["AT"] = toks[m].value
                k = m + 1
                continue
        break
    return k


_HEADED = frozenset({"person_deictic", "thing_deictic", "unknown"})
"""Kinds of token a head word of a description is ("lady", "one", "sister")."""


def _predicates(toks: Sequence[Token], ws: Sequence[str], j: int) -> bool:
    """Whether the word at ``j`` follows a copula ("she's the lady sitting on the couch", "he is
    the one waving"): a head there names the person said before, it starts no one new."""
    k = j - 1
    while k >= 0 and toks[k].kind == "ignore" and _said(toks[k], ws) not in COPULAS:
        k -= 1
    return k >= 0 and (_said(toks[k], ws) in COPULAS or ws[toks[k].start] in _PREDICATED)


def _clothing(toks: Sequence[Token], ws: Sequence[str], m: int, lexicon: Lexicon,
              slots: dict[str, Filler]) -> int:
    """Colour and garment from ``m`` ("a red shirt", "blue jackets"); the index after, or 0."""
    while m < len(toks) and toks[m].kind == "ignore":
        m += 1
    colour = lexicon.describe.colours.get(_said(toks[m], ws)) if m < len(toks) else None
    if colour is not None:
        m += 1
    if m < len(toks) and toks[m].kind == "garment":
        if colour is None and m + 1 < len(toks):  # "the shirt red" (Spanish order)
            colour = lexicon.describe.colours.get(_said(toks[m + 1], ws))
            if colour is not None:
                slots["COLOUR"] = colour
                slots["GARMENT"] = toks[m].value
                return m + 2
        if colour:
            slots["COLOUR"] = colour
        slots["GARMENT"] = toks[m].value
        return m + 1
    if colour is not None:
        slots["COLOUR"] = colour
        return m
    return 0
