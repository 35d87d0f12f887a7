"""Conceptual Dependency structures, in the paper's notation.

A CD is a primitive and its slots: ``(PTRANS (ACTOR robot) (OBJECT robot) (FROM NIL)
(TO kitchen))``. A slot holds a *filler*:

- an atom (a plain ``str``): ``kitchen``, ``robot``; canonical atoms are lower-case;
- ``NIL``: not known yet; fusion, the world model or a script fills it later;
- ``?``: the unknown a question asks for, ``(LOC (OBJECT newspaper) (AT ?))``;
- a variable ``?name``, bound when a pattern matches (scripts, fusion, lexicon templates);
- a quoted utterance, ``Quote("robot come to the kitchen")`` (it may hold ``?variables``);
- a nested CD.

A slot that is absent reads as NIL, and two CDs are equal when their non-NIL slots are, in
any order: the paper writes the same ATRANS with FROM before TO and after it.
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from functools import lru_cache
from typing import TypeAlias, TypeGuard, overload

from .errors import VirbotError

NIL = "NIL"
ASK = "?"

# MODE ? makes a yes/no question of an act: (PTRANS (ACTOR mother) (OBJECT milk) (TO glass) (MODE ?)).
# RESULT is the state an act leaves (docs/arenas.md): PROPEL has no direction, so "open the
# fridge" is (PROPEL ... (RESULT (STATE (OBJECT fridge) (VALUE open)))) and "close" says closed.
ACT_SLOTS = ("ACTOR", "OBJECT", "FROM", "TO", "INSTRUMENT", "MODE", "RESULT")
PRIMITIVES: dict[str, tuple[str, ...]] = {
    # Schank's acts, as the paper lists them, then the rest of his set.
    "ATRANS": ACT_SLOTS, "PTRANS": ACT_SLOTS, "ATTEND": ACT_SLOTS, "MOVE": ACT_SLOTS,
    "GRASP": ACT_SLOTS, "PROPEL": ACT_SLOTS, "SPEAK": ACT_SLOTS,
    "MTRANS": ACT_SLOTS, "MBUILD": ACT_SLOTS, "INGEST": ACT_SLOTS, "EXPEL": ACT_SLOTS,
    # States: who has what (the paper's POSSESS), where a thing is (for questions), and what
    # someone is doing (the active script and step).
    "POSSESS": ("OBJECT", "VALUE"),
    "LOC": ("OBJECT", "AT"),
    "DOING": ("ACTOR", "SCRIPT", "STEP"),
    # A thing's physical state: a cabinet's door open or closed (the RESULT of a PROPEL).
    "STATE": ("OBJECT", "VALUE"),
    # What a thing is: "what is that?" asks (ISA (OBJECT NIL) (VALUE ?)), the gesture says which.
    "ISA": ("OBJECT", "VALUE"),
    # Not an act but a word about the robot's own goals: "stop" cancels the one under way.
    "STOP": ("ACTOR",),
    # Descriptions, fillers only (docs/gpsr.md): a person picked out by what they look like
    # and where they are ("the person raising their left arm in the office"), and the answer
    # to a question the robot must find out before it speaks ("how many drinks...").
    "PERSON": ("NAME", "GESTURE", "POSE", "COLOUR", "GARMENT", "AT"),
    "ANSWER": ("QUESTION", "OF"),
}
STATES = frozenset({"POSSESS", "LOC", "DOING", "STATE", "ISA"})
DESCRIPTIONS = frozenset({"PERSON", "ANSWER"})
_EXTRAS = frozenset({"INSTRUMENT", "MODE", "RESULT"})


@dataclass(frozen=True)
class Quote:
    """A quoted utterance, the OBJECT of a SPEAK."""

    text: str

    def __str__(self) -> str:
        return f'"{self.text}"'


def is_var(x: object) -> TypeGuard[str]:
    """True for a pattern variable such as ``?actor`` (``?`` alone is a question's unknown)."""
    return isinstance(x, str) and len(x) > 1 and x[0] == "?"


@dataclass(frozen=True, eq=False)
class CD:
    """One Conceptual Dependency structure; slots keep the order they were written in."""

    primitive: str
    slots: tuple[tuple[str, Filler], ...] = ()

    def __post_init__(self) -> None:
        # An empty filler is NIL: a place no name fits (a thing outside every room) is not
        # known, and "(AT )" is no CD the reader reads.
        for _, v in self.slots:
            if type(v) is str and not v:
                object.__setattr__(self, "slots", tuple((n, NIL if type(w) is str and not w else w)
                                                        for n, w in self.slots))
                break

    @classmethod
    def of(cls, primitive: str, **slots: Filler) -> CD:
        """Build a CD from keyword slots; ``from_`` names FROM (Python reserves ``from``)."""
        return cls(primitive, tuple((k.rstrip("_").upper(), v) for k, v in slots.items()))

    def get(self, slot: str) -> Filler:
        """The filler of a slot, NIL when the slot is absent."""
        for name, value in self.slots:
            if name == slot:
                return value
        return NIL

    def with_slot(self, slot: str, value: Filler) -> CD:
        """A copy with one slot set (appended when it was absent)."""
        if any(name == slot for name, _ in self.slots):
            return CD(self.primitive, tuple((n, value if n == slot else v) for n, v in self.slots))
        return CD(self.primitive, self.slots + ((slot, value),))

    def nil_slots(self) -> tuple[str, ...]:
        """The slots still to be filled, in the primitive's canonical order (INSTRUMENT and
        MODE are never missing: they are extras)."""
        return tuple(s for s in self.slot_names() if self.get(s) == NIL and s not in _EXTRAS)

    def slot_names(self) -> tuple[str, ...]:
        return PRIMITIVES.get(self.primitive, tuple(n for n, _ in self.slots))

    def _key(self) -> tuple[object, ...]:
        # NIL slots count as absent; the type test first spares a CD filler a comparison with NIL
        return (self.primitive, tuple(sorted((n, v._key() if type(v) is CD else v) for n, v in self.slots
                                             if type(v) is not str or v != NIL)))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, CD) and (self is other or (self.primitive == other.primitive
                                                              and self._key() == other._key()))

    def __hash__(self) -> int:
        return hash(self._key())

    def __str__(self) -> str:
        return "(" + " ".join([self.primitive, *(f"({n} {v})" for n, v in self.slots)]) + ")"

    def __repr__(self) -> str:
        return f"CD<{self}>"

    def to_json(self) -> dict[str, object]:
        """A JSON-ready form: {"primitive": ..., "ACTOR": ..., ...}; quotes as {"quote": text}."""
        return {"primitive": self.primitive, **{n: _filler_json(v) for n, v in self.slots}}


Filler: TypeAlias = "str | Quote | CD"


def _filler_key(v: Filler) -> object:
    return v._key() if isinstance(v, CD) else v


def _filler_json(v: Filler) -> object:
    if isinstance(v, CD):
        return v.to_json()
    if isinstance(v, Quote):
        return {"quote": v.text}
    return v


# ---------------------------------------------------------------------------------- parsing

_TOKEN = re.compile(r'\s+|;[^\n]*|(?P<open>\()|(?P<close>\))|(?P<quote>["“][^"”\n]*["”])|'
                    r'(?P<atom>[^\s()"“”;]+)|(?P<bad>.)')


def _tokens(text: str) -> Iterator[tuple[str, str, int]]:
    """(kind, text, offset) for each token; whitespace and ``;`` comments are skipped."""
    for m in _TOKEN.finditer(text):
        kind = m.lastgroup
        if kind == "bad":
            what = "unterminated quote" if m.group() in '"“' else f"unexpected character {m.group()!r}"
            raise _ParseError(what, m.start())
        if kind:
            yield kind, m.group(), m.start()


class _ParseError(Exception):
    def __init__(self, message: str, offset: int) -> None:
        super().__init__(message)
        self.offset = offset


def _position(text: str, offset: int) -> tuple[int, int]:
    line = text.count("\n", 0, offset) + 1
    return line, offset - (text.rfind("\n", 0, offset) + 1) + 1


MAX_DEPTH = 32
"""CDs nested deeper than this are a mistake (the paper's go to three levels)."""


class _Parser:
    def __init__(self, text: str) -> None:
        self.text = text
        self.toks = list(_tokens(text))
        self.i = 0
        self.depth = 0

    def peek(self) -> tuple[str, str, int]:
        return self.toks[self.i] if self.i < len(self.toks) else ("end", "", len(self.text))

    def take(self, kind: str, what: str) -> tuple[str, str, int]:
        tok = self.peek()
        if tok[0] != kind:
            found = "the end of the text" if tok[0] == "end" else repr(tok[1])
            raise _ParseError(f"expected {what}, found {found}", tok[2])
        self.i += 1
        return tok

    def cd(self) -> CD:
        _, _, start = self.take("open", "'(' opening a CD")
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise _ParseError(f"CDs nested more than {MAX_DEPTH} deep", start)
        try:
            return self._slots()
        finally:
            self.depth -= 1

    def _slots(self) -> CD:
        _, head, at = self.take("atom", "a CD primitive such as PTRANS")
        primitive = head.upper()
        if primitive not in PRIMITIVES:
            raise _ParseError(f"unknown CD primitive {head!r} (known: {', '.join(PRIMITIVES)})", at)
        allowed = PRIMITIVES[primitive]
        slots: list[tuple[str, Filler]] = []
        while self.peek()[0] == "open":
            self.i += 1
            _, name, at = self.take("atom", "a slot name such as ACTOR")
            slot = name.upper()
            if slot not in allowed:
                raise _ParseError(f"{primitive} has no slot {name!r} (its slots: {' '.join(allowed)})", at)
            if any(n == slot for n, _ in slots):
                raise _ParseError(f"slot {slot} given twice", at)
            slots.append((slot, self.filler()))
            self.take("close", f"')' closing the {slot} slot")
        self.take("close", f"')' closing the {primitive} CD, or a '(' opening a slot")
        return CD(primitive, tuple(slots))

    def filler(self) -> Filler:
        kind, text, at = self.peek()
        if kind == "open":
            return self.cd()
        if kind == "quote":
            self.i += 1
            return Quote(text[1:-1])
        if kind == "atom":
            self.i += 1
            return NIL if text.upper() == NIL else text
        found = "the end of the text" if kind == "end" else repr(text)
        raise _ParseError(f"expected a slot filler (an atom, NIL, a quote or a CD), found {found}", at)


def parse_all(text: str, source: str = "<text>") -> list[CD]:
    """Every CD in ``text``, in order; errors name ``source:line:column``."""
    p = _Parser("")
    try:
        p = _Parser(text)
        out = []
        while p.peek()[0] != "end":
            out.append(p.cd())
        return out
    except _ParseError as e:
        raise VirbotError(str(e), source, *_position(text, e.offset)) from None


def parse(text: str, source: str = "<text>") -> CD:
    """Exactly one CD; ``str(parse(x))`` gives ``x`` back, spaced canonically."""
    cds = parse_all(text, source)
    if len(cds) != 1:
        raise VirbotError(f"expected one CD, found {len(cds)}", source, 1, 1)
    return cds[0]


# --------------------------------------------------------------------------------- matching

Bindings = Mapping[str, Filler]


def match(pattern: CD, cd: CD, bindings: Bindings | None = None) -> dict[str, Filler] | None:
    """Bindings that make ``pattern`` describe ``cd``, or None.

    Variables live in the pattern only. NIL in the pattern means "anything"; a variable
    meeting NIL in ``cd`` stays unbound (a step "the actor goes to the kitchen" still matches
    a PTRANS whose FROM nobody saw). Quotes match word by word, ``?x`` matching one word.
    """
    return _unify(pattern, cd, dict(bindings or {}), symmetric=False)


def unify(a: CD, b: CD, bindings: Bindings | None = None) -> dict[str, Filler] | None:
    """Like :func:`match` but symmetric: variables and NIL on either side (fusion's test of
    whether two CDs can describe the same event)."""
    return _unify(a, b, dict(bindings or {}), symmetric=True)


def _unify(p: Filler, v: Filler, b: dict[str, Filler], symmetric: bool) -> dict[str, Filler] | None:
    if is_var(p) and p in b:
        p = b[p]
    if symmetric and is_var(v) and v in b:
        v = b[v]
    if p == NIL or (symmetric and v == NIL):
        return b
    if is_var(p):
        if v != NIL and not (is_var(v) and v == p):
            b[p] = v
        return b
    if symmetric and is_var(v):
        b[v] = p
        return b
    if isinstance(p, CD):
        if not isinstance(v, CD) or p.primitive != v.primitive:
            return None
        for slot, pf in p.slots:
            if _unify(pf, v.get(slot), b, symmetric) is None:
                return None
        if symmetric:
            for slot, vf in v.slots:
                if all(n != slot for n, _ in p.slots) and _unify(NIL, vf, b, symmetric) is None:
                    return None
        return b
    if isinstance(p, Quote):
        return _unify_quote(p, v, b) if isinstance(v, Quote) else None
    return b if p == v else None


_WORD = re.compile(r"\??[\w'’-]+")


@lru_cache(maxsize=4096)
def _words(text: str) -> tuple[str, ...]:
    """A quote's words (scripts match the same few quotes again and again: cached)."""
    return tuple(w.lower() for w in _WORD.findall(text))


def _unify_quote(p: Quote, v: Quote, b: dict[str, Filler]) -> dict[str, Filler] | None:
    pw, vw = _words(p.text), _words(v.text)
    if len(pw) != len(vw):
        return None
    for x, y in zip(pw, vw):
        if is_var(x):
            if b.setdefault(x, y) != y:
                return None
        elif x != y:
            return None
    return b


@overload
def substitute(x: CD, bindings: Bindings) -> CD: ...
@overload
def substitute(x: Filler, bindings: Bindings) -> Filler: ...
def substitute(x: Filler, bindings: Bindings) -> Filler:
    """``x`` with its bound variables replaced (inside quotes too); unbound ones stay."""
    if isinstance(x, CD):
        return CD(x.primitive, tuple((n, substitute(v, bindings)) for n, v in x.slots))
    if isinstance(x, Quote):
        return Quote(_WORD.sub(lambda m: str(bindings.get(m.group(), m.group())), x.text))
    return bindings.get(x, x) if is_var(x) else x


def variables(x: Filler) -> set[str]:
    """The variables ``x`` mentions."""
    if isinstance(x, CD):
        return set().union(*(variables(v) for _, v in x.slots))
    if isinstance(x, Quote):
        return {w for w in _WORD.findall(x.text) if is_var(w)}
    return {x} if is_var(x) else set()
