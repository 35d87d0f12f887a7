"""The verb lexicon: each verb's frames (CD templates with roles), the word lists
that name nothing, the phrase table of the vocabulary; read from ``lexicon.toml`` with
every mistake placed at its file and line."""

from __future__ import annotations

import itertools
import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any

from ..core.cd import CD, Filler, Quote, is_var, parse_all, substitute, variables
from ..core.english import plural
from ..core.errors import VirbotError
from ..core.files import data_path, display, load_toml
from ..core.vocabulary import Kind, Vocabulary, words

ROLES = frozenset({"object", "place", "person", "companion", "source", "target", "message",
                   "subject", "purpose", "question", "goal"})
"""What a frame may need. ``goal``: the place was said after to/into/on..., not bare (its
variable is ?place: "bring Liam to the kitchen" guides him, "bring me the bed" does not)."""
FRAME_VARIABLES = frozenset({f"?{r}" for r in ROLES - {"question", "goal"}}
                            | {"?actor", "?speaker", "?hands", "?answer", "?listener"})
"""What a frame's CD may say with a variable: a role, who acts, who speaks, the actor's hands
(:meth:`Language._clause_cds` fills exactly these; ``?answer`` is the ANSWER to the clause's
``question``, of its target; ``?listener`` the last person an earlier clause named, else
the speaker: "find the waving person and answer a quiz" answers that person). Any other
``?word`` would stay unfilled and become NIL: a robot saying "NIL" for a misspelt ``?mesage``."""
PREPOSITIONS = ("goal", "source", "with", "for", "transparent")
DEICTICS = ("place_deictic", "thing_deictic", "person_deictic")
DESCRIBING = ("gesture", "pose", "colour", "garment", "info", "compare", "talk")
"""[describe] tables of phrases (atom = what people say), each a token kind of its own."""
_ARTICLES = frozenset({"the", "a", "an"})
"""Words a speaker of a language without articles leaves out of what is asked ("tell him day
of week"): a question's phrase is known without them too (one word alone is too short to tell)."""
_DESCRIBE_LISTS = ("heads", "at", "wearing", "any_object")
"""[describe] lists of words that are properties of words, not tokens of their own."""
_WORD_LISTS = ("ignore", *PREPOSITIONS, *DEICTICS, "speaker", "robot", "clause", "anaphoric",
               "yes_no", "determiners", "negation", "correction", "hesitation", "prior", "later")


@dataclass(frozen=True)
class Frame:
    """One reading of a verb: the roles it needs and the CD templates they fill."""

    needs: frozenset[str]
    cds: tuple[CD, ...]
    """Usually one CD; a few readings are a short sequence ("look for X in R": go to R, then
    look), written one after the other in the frame's ``cd``."""
    uses: frozenset[str] = frozenset()
    """The variables its CDs mention (worked out once: every sentence asks)."""
    builds: tuple[Callable[[Mapping[str, Filler]], CD], ...] = ()
    """Each CD of ``cds`` as a function of the bindings of its variables (compiled once)."""


@dataclass(frozen=True)
class Verb:
    name: str
    frames: tuple[Frame, ...]
    message: bool = False
    """True for tell/say: the words after the verb are the quoted message."""
    unsaid_object: bool = False
    """Its object may go unsaid when a clause before gave one ("Grab the hammer. Place on the
    rack.")."""
    unsaid_person: bool = False
    """Whom it acts on may go unsaid when a clause before named someone ("find the person
    waving and greet", "find her and guide to the exit")."""
    asks: str = ""
    """The question the verb itself asks (``count`` for "how many"), when a frame speaks an
    ``?answer``; otherwise a word of the clause says it ("the lightest", "the name")."""
    says: frozenset[str] = frozenset()
    """Messages that are this act when told: "say bonjour to Robin" greets her (a tell or say
    whose whole message, past an article, is one of these)."""


@dataclass(frozen=True)
class Lexicon:
    """Phrase table, verbs and replies, read from the lexicon file and the vocabulary."""

    phrases: dict[tuple[str, ...], tuple[str, str]] = field(hash=False)
    trie: Trie = field(hash=False)
    """The phrase table as a tree of words, for the longest match in one pass."""
    verbs: dict[str, Verb] = field(hash=False)
    repeat: str
    anaphoric: frozenset[str]
    determiners: frozenset[str] = frozenset()
    """Words after which a name must follow ("the ..."): an unknown word there is a thing
    nobody here knows, so the hypothesis makes no sense (misheard "the farther")."""
    describe: Describe = field(default_factory=lambda: Describe())
    """How people are described and what questions ask ([describe])."""
    social: dict[tuple[str, ...], str] = field(default_factory=dict, hash=False)
    """What people say to be kind ("thank you"), as words, and the robot's reply ([social])."""


@dataclass(frozen=True)
class Describe:
    """The [describe] section's lists: which words head a person description, which put a
    person somewhere, which introduce clothing, which mean any object; and the colours by
    their words (an arena's "orange" fruit is still a colour in "an orange coat")."""

    heads: frozenset[str] = frozenset()
    at: frozenset[str] = frozenset()
    wearing: frozenset[str] = frozenset()
    any_object: frozenset[str] = frozenset()
    colours: dict[str, str] = field(default_factory=dict, hash=False)


def load_lexicon(vocabulary: Vocabulary, path: Path | None = None) -> Lexicon:
    """Read the verb lexicon; every mistake names the file and line."""
    path = path or data_path("scenes", "lexicon.toml")
    data, lines = load_toml(path)
    source = _Source(display(path), lines)

    known = set(data) - {"words", "verbs", "replies", "describe", "social"}
    if known:
        raise source.fail(f"unknown section [{sorted(known)[0]}]", f"[{sorted(known)[0]}")
    word_lists = _word_lists(data, source)
    _add_names_and_words(vocabulary, word_lists, source)
    describe = _describe(data.get("describe", {}), source)

    verbs: dict[str, Verb] = {}
    for name, spec in data.get("verbs", {}).items():
        verbs[name] = _read_verb(name, spec, source)
    repeat = data.get("replies", {}).get("repeat")
    if not isinstance(repeat, str):
        raise VirbotError("[replies] needs repeat = \"...\" (what the robot says when lost)", source.where, None)
    phrases = source.phrases
    return Lexicon(phrases, _trie(phrases), verbs, repeat,
                   frozenset(words(w) for w in word_lists.get("anaphoric", [])),
                   frozenset(words(w) for w in word_lists.get("determiners", [])), describe,
                   _social(data.get("social", {}), source))


def _social(table: object, source: _Source) -> dict[tuple[str, ...], str]:
    if not isinstance(table, dict):
        raise source.fail("[social] must be a table of phrase = \"reply\"", "[social")
    out: dict[tuple[str, ...], str] = {}
    for phrase, reply in table.items():
        if not isinstance(reply, str) or not reply.strip():
            raise source.fail(f"[social] {phrase!r}: the reply must be words in quotes", phrase)
        for p in source.alternatives(phrase):
            out[tuple(words(p).split())] = reply
    return out


_CHOICE = re.compile(r"\{([^{}]*)\}")


def alternatives(phrase: str) -> list[str]:
    """Every phrase a listed one stands for: "{raising|lifting} {their|her} left arm" is four
    (people say a gesture many ways; the lexicon lists the parts once). ValueError for
    braces that nest or do not pair, or more than :data:`MAX_VARIANTS` phrases."""
    if "{" not in phrase and "}" not in phrase:
        return [phrase]
    parts = _CHOICE.split(phrase)  # text, choices, text, choices, ... text
    if any("{" in text or "}" in text for text in parts[::2]):
        raise ValueError(f"braces must pair and not nest: {phrase[:60]!r}")
    options = [[text] if k % 2 == 0 else text.split("|") for k, text in enumerate(parts)]
    if math.prod(len(o) for o in options) > MAX_VARIANTS:
        raise ValueError(f"more than {MAX_VARIANTS} phrases in {phrase[:60]!r}")
    return [" ".join("".join(words).split()) for words in itertools.product(*options)]


MAX_VARIANTS = 1000
"""The most phrases one listed phrase may stand for (a few dozen in practice)."""


Trie = dict[str, "tuple[tuple[str, str] | None, Trie]"]
"""word -> (what the phrase ending here is, or None; the phrases that go on)."""


def _trie(phrases: dict[tuple[str, ...], tuple[str, str]]) -> Trie:
    root: Trie = {}
    for key, hit in phrases.items():
        node = root
        for n, word in enumerate(key):
            here, below = node.get(word, (None, {}))
            node[word] = (hit if n == len(key) - 1 else here, below)
            node = below
    return root


@dataclass
class _Source:
    """The lexicon file being read (its name and lines, to place mistakes) and the phrase
    table it fills."""

    where: str
    lines: list[str]
    phrases: dict[tuple[str, ...], tuple[str, str]] = field(default_factory=dict)

    def line_containing(self, text: str, start: int = 0) -> int | None:
        for i, line in enumerate(self.lines[start:], start + 1):
            if text in line:
                return i
        return None

    def fail(self, msg: str, near: str) -> VirbotError:
        return VirbotError(msg, self.where, self.line_containing(near))

    def alternatives(self, listed: str) -> list[str]:
        try:
            return alternatives(listed)
        except ValueError as e:
            raise self.fail(str(e), listed[:40]) from None

    def add(self, phrase: str, kind: str, value: str, near: str) -> None:
        key = tuple(words(phrase).split())
        if not key:
            raise self.fail(f"empty phrase in {kind}", near)
        old = self.phrases.get(key)
        if old is not None and old != (kind, value):
            raise self.fail(f"{phrase!r} is both {old[0]} {old[1]!r} and {kind} {value!r}", f'"{phrase}"')
        self.phrases[key] = (kind, value)


def _word_lists(data: dict[str, Any], source: _Source) -> dict[str, Any]:
    """The [words] section, checked: known lists, each a list of strings."""
    word_lists: dict[str, Any] = data.get("words", {})
    for kind, items in word_lists.items():
        if kind not in _WORD_LISTS:
            raise source.fail(f"unknown word list {kind!r} (lists: {', '.join(_WORD_LISTS)})", f"{kind} =")
        if not isinstance(items, list) or not all(isinstance(x, str) for x in items):
            raise source.fail(f"{kind} must be a list of strings", f"{kind} =")
    return word_lists


def _add_names_and_words(vocabulary: Vocabulary, word_lists: dict[str, Any], source: _Source) -> None:
    """The vocabulary's names (and plurals of furniture and objects), then the word lists,
    into the phrase table."""
    phrases = source.phrases
    # Entities first: an alias such as "the father" outranks the ignored word "the".
    for entry in vocabulary:
        for alias in entry.aliases:
            phrases.setdefault(tuple(alias.split()), ("entity", entry.name))
    for entry in vocabulary:
        if entry.kind in (Kind.OBJECT, Kind.FURNITURE):  # "the plates", "the chairs"
            for alias in entry.aliases:
                phrases.setdefault(tuple(plural(alias).split()), ("entity", entry.name))
    for kind in _WORD_LISTS:
        if kind in ("anaphoric", "determiners"):  # properties of words, not words of their own
            continue
        for phrase in (x for listed in word_lists.get(kind, []) for x in source.alternatives(listed)):
            key = tuple(words(phrase).split())
            if phrases.get(key, ("", ""))[0] == "entity":
                continue  # a name is a name: "hall" stays the hallway
            source.add(phrase, kind, words(phrase), f'"{phrase}"')


def _describe(table: object, source: _Source) -> Describe:
    """The [describe] section: phrase tables into the phrase table (a name of the house keeps
    its meaning), word lists as properties."""
    if not isinstance(table, dict):
        raise source.fail("[describe] must be a table", "[describe]")
    lists: dict[str, frozenset[str]] = {}
    colours: dict[str, str] = {}
    for kind, spec in table.items():
        if kind in _DESCRIBE_LISTS:
            if not isinstance(spec, list) or not all(isinstance(x, str) for x in spec):
                raise source.fail(f"{kind} must be a list of strings", f"{kind} =")
            spec = [x for listed in spec for x in source.alternatives(listed)]  # "{big|little} sister"
            lists[kind] = frozenset(words(x) for x in spec)
            if kind == "wearing":  # a word of its own unless it is a preposition too ("in a red coat")
                for x in spec:
                    if tuple(words(x).split()) not in source.phrases:
                        source.add(x, "wearing", words(x), f'"{x}"')
            continue
        if kind not in DESCRIBING:
            raise source.fail(f"unknown [describe] entry {kind!r} (known: {', '.join(DESCRIBING + _DESCRIBE_LISTS)})",
                              f"{kind} =")
        if not isinstance(spec, dict):
            raise source.fail(f"{kind} must be a table of atom = [phrases]", f"{kind} =")
        for atom_, phrases in spec.items():
            if not isinstance(phrases, list) or not phrases or not all(isinstance(x, str) for x in phrases):
                raise source.fail(f"{kind}.{atom_}: needs a non-empty list of phrases", f"{atom_} =")
            for phrase in (x for listed in phrases for x in source.alternatives(listed)):
                if kind == "colour":
                    colours[words(phrase)] = atom_
                if source.phrases.get(tuple(words(phrase).split()), ("", ""))[0] != "entity":
                    source.add(phrase, kind, atom_, f'"{phrase}"')
                bare = tuple(w for w in words(phrase).split() if w not in _ARTICLES)
                if kind == "talk" and len(bare) > 1 and bare not in source.phrases:
                    source.phrases[bare] = (kind, atom_)  # "what is day of week", "name of our team"
    return Describe(lists.get("heads", frozenset()), lists.get("at", frozenset()),
                    lists.get("wearing", frozenset()), lists.get("any_object", frozenset()), colours)


def _read_verb(name: str, spec: object, source: _Source) -> Verb:
    """One [verbs.NAME] table: its frames, and its words added to the phrase table."""
    head = f"[verbs.{name}]"
    head_line = source.line_containing(head) or 0
    if (not isinstance(spec, dict) or not isinstance(spec.get("words"), list) or not spec["words"]
            or not all(isinstance(w, str) for w in spec["words"])):
        raise source.fail(f"verb {name}: needs a non-empty list of words (strings)", head)
    if not isinstance(spec.get("frames", []), list):
        raise source.fail(f"verb {name}: frames must be a list of {{cd = \"(...)\"}} tables", head)
    frames = [_read_frame(name, f, head_line, source) for f in spec.get("frames", [])]
    if not frames:
        raise source.fail(f"verb {name}: needs at least one frame", head)
    asks = spec.get("asks", "")
    if not isinstance(asks, str):
        raise source.fail(f"verb {name}: asks must be an atom (the question, e.g. \"count\")", head)
    says = spec.get("says", [])
    if not isinstance(says, list) or not all(isinstance(x, str) for x in says):
        raise source.fail(f"verb {name}: says must be a list of strings (the messages that are this act)", head)
    verb = Verb(name, tuple(frames), message=bool(spec.get("message", False)),
                unsaid_object=bool(spec.get("unsaid_object", False)),
                unsaid_person=bool(spec.get("unsaid_person", False)), asks=asks,
                says=frozenset(words(x) for listed in says for x in source.alternatives(listed)))
    for listed in spec["words"]:
        for w in source.alternatives(listed):
            source.add(w, "verb", name, f'"{listed}"')
    return verb


def _read_frame(name: str, f: object, head_line: int, source: _Source) -> Frame:
    """One frame of verb ``name``: its CDs and the roles it needs, checked."""
    where = source.where
    text = f.get("cd") if isinstance(f, dict) else None
    line = source.line_containing(str(text), head_line) if text else head_line or None
    if not isinstance(text, str):
        raise VirbotError(f"verb {name}: each frame needs a cd = \"(...)\"", where, line)
    assert isinstance(f, dict)
    try:
        cds = tuple(parse_all(text, where))
    except VirbotError as e:
        raise VirbotError(e.message, where, line) from None
    if not cds:
        raise VirbotError(f"verb {name}: a frame's cd holds no CD", where, line)
    unknown = sorted(set().union(*(variables(cd) for cd in cds)) - FRAME_VARIABLES)
    if unknown:
        raise VirbotError(f"verb {name}: unknown role {unknown[0]!r} in the frame's cd (roles: "
                          f"{', '.join(sorted(FRAME_VARIABLES))})", where, line)
    needs = f.get("needs", [])
    bad = [n for n in needs if not isinstance(n, str) or n not in ROLES] if isinstance(needs, list) \
        else [str(needs)]
    if bad:
        raise VirbotError(f"verb {name}: unknown role {bad[0]!r} (roles: {', '.join(sorted(ROLES))})",
                          where, line)
    return Frame(frozenset(needs), cds, frozenset().union(*(variables(cd) for cd in cds)),
                 tuple(_compiled(cd) for cd in cds))


def _quoted(quote: Quote, b: Mapping[str, Filler]) -> Filler:
    return substitute(quote, b)


def _compiled(cd: CD) -> Callable[[Mapping[str, Filler]], CD]:
    """``cd`` with its variables replaced by the bindings given, as a function: what
    :func:`~virbot_vr.core.cd.substitute` does, without looking at every slot each time
    (the slots that hold no variable are copied as they are)."""
    template = list(cd.slots)
    bound: list[tuple[int, str, str]] = []  # a slot that is a variable: its binding
    built: list[tuple[int, str, Callable[[Mapping[str, Filler]], Filler]]] = []  # a CD or a quote with variables
    for i, (name, v) in enumerate(cd.slots):
        if is_var(v):
            bound.append((i, name, v))
        elif isinstance(v, CD):
            built.append((i, name, _compiled(v)))
        elif isinstance(v, Quote) and variables(v):
            built.append((i, name, partial(_quoted, v)))
    primitive = cd.primitive

    def build(b: Mapping[str, Filler]) -> CD:
        slots = template.copy()
        for i, name, x in bound:
            slots[i] = (name, b[x])
        for i, name, f in built:
            slots[i] = (name, f(b))
        return CD(primitive, tuple(slots))
    return build
