"""Why a hypothesis is refused, in words for the person: the unknown name, the role a verb
lacks ("Sorry, you said 'follow' but not who.")."""

from __future__ import annotations

import re
from dataclasses import dataclass

from .lexicon import Verb
from .tokens import Token


@dataclass(frozen=True)
class Refusal:
    """Why a hypothesis was refused: ``why`` for ``--explain`` and the event stream, ``say``
    what the robot tells the person ("" when asking to repeat is all it can do)."""

    why: str
    say: str = ""


@dataclass(frozen=True)
class Unlikely:
    """A hypothesis that makes sense but fits the context badly ("mail" while making
    breakfast): passed over for one that fits, kept when none does. Context reranks; it never
    vetoes what was clearly said."""

    why: str


_WORDS_AND_STOPS = re.compile(r"[\w'’-]+|[.!?;]")


def unknown_proper_name(hypothesis: str, toks: list[Token]) -> str:
    """A capitalised word inside a typed sentence that names nothing known ("Find Maria in the
    office" in an arena without a Maria): a name nobody here knows, not a filler to skip.
    Recognisers write lower case, so this is for typed text only."""
    said = _WORDS_AND_STOPS.findall(hypothesis)
    names = {w.strip("'").lower() for before, w in zip([".", *said], said)
             if w[:1].isupper() and before not in ".!?;" and w != "I" and not w.startswith(("I'", "I’"))}
    return next((t.value for t in toks if t.kind == "unknown" and t.value in names), "") if names else ""


_ASKED = {"message": "what to say", "object": "what", "place": "where", "target": "what", "person": "who",
          "companion": "with whom", "source": "from where", "subject": "who", "purpose": "what for",
          "question": "what to find out", "goal": "where to"}
"""How the robot asks for a role nobody filled, the most telling first."""


def missing(verb: Verb, present: set[str]) -> str:
    """What the nearest frame of ``verb`` lacks, as the robot says it ("what", "where")."""
    rank = list(_ASKED)
    lacking = min((f.needs - present for f in verb.frames),
                  key=lambda roles: (len(roles), sorted(rank.index(r) for r in roles)))
    return " and ".join(dict.fromkeys(_ASKED[r] for r in sorted(lacking, key=rank.index))) or "what to do"
