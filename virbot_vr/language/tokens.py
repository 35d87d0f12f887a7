"""The unit the reader works on: a word or phrase recognised as one thing."""

from __future__ import annotations

from typing import NamedTuple

from ..core.cd import CD


class Token(NamedTuple):
    """A word or phrase of the sentence, recognised as one thing (a tuple: the reader makes
    tens of thousands a second)."""

    kind: str
    """entity, verb, unknown, described (a person described: ``cd``), or one of the
    lexicon's word lists (goal, thing_deictic, gesture...)."""
    value: str
    """The entity's or verb's canonical name, the atom of a described word (waving); the
    words themselves otherwise."""
    start: int
    end: int
    """Word positions [start, end) in the normalised sentence."""
    cd: CD | None = None
    """The description of a ``described`` person: (PERSON (GESTURE waving) (AT office))."""
