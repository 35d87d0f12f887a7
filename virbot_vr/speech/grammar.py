"""The house's JSGF grammar: ``scenes/<scene>/grammar.jsgf.in`` filled with the scene's words.

The template spells out the sentences; this module fills its fields with every alias of the
vocabulary and the lexicon's verb words, so a researcher who adds a thing to the house can say
it at once. Only words the bundled pronouncing dictionary can say go in; every mistake of the
template names its file and line. Pure text: the recogniser (the one module that imports
pocketsphinx) compiles what this builds.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import lru_cache, partial
from pathlib import Path

from ..core.errors import VirbotError
from ..core.files import display, read_text, scene_dir
from ..core.vocabulary import Entry, Vocabulary, words
from ..language.understanding import Language

_FIELD = re.compile(r"\{([a-z]+)(?:\s+([a-z][a-z0-9-]*))?(?:\s*:\s*([^{}]*))?\}")


@lru_cache(maxsize=1)
def dictionary_words() -> frozenset[str]:
    """The words the bundled pronouncing dictionary can say (alternates like read(2) folded)."""
    # Imported here: the recogniser builds grammars, and only it may import pocketsphinx,
    # which knows where the bundled model (and its dictionary) lies.
    from .recogniser import bundled_model

    path = bundled_model().parent / "cmudict-en-us.dict"
    with open(path, encoding="utf-8") as f:
        return frozenset(line.split(" ", 1)[0].split("(", 1)[0] for line in f if line.strip())


@dataclass(frozen=True)
class Grammar:
    """A filled-in grammar: the JSGF text and what went into it."""

    text: str
    aliases: dict[str, tuple[str, ...]]
    """Field (objects, places, people, robot) -> the aliases written into the grammar."""
    left_out: tuple[str, ...]
    """Aliases the pronouncing dictionary cannot say ("tpr8"), so the grammar lacks them."""
    slots: dict[str, tuple[str, ...]]
    """Field (objects, places, people) -> every name or alias of that kind the filled grammar
    says (the template may write some itself: "| dad | mom"): the words one slot can be."""


def build_grammar(language: Language, template: Path | None = None, scene: str = "kitchen",
                  keep: Callable[[Entry], bool] | None = None) -> Grammar:
    """Fill the scene's grammar template with its vocabulary and lexicon; every mistake of the
    template names its file and line. ``keep`` leaves out the things it says no to (a
    script's context grammar: only the objects the script makes likely)."""
    template = template or scene_dir(scene) / "grammar.jsgf.in"
    where = display(template)
    known = dictionary_words()
    vocabulary, lexicon = language.vocabulary, language.lexicon
    kinds = {"objects": ("object",), "places": ("room", "furniture"), "furniture": ("furniture",),
             "people": ("person",), "robot": ("robot",)}
    aliases, left_out = _sayable_aliases(vocabulary, kinds, keep, known)

    def fill(m: re.Match[str], line: int) -> str:
        kind, name, chosen = m.group(1), m.group(2), m.group(3)
        if kind in kinds and name == "names" and chosen is None:
            said = [e.name.replace("-", " ") for e in vocabulary if e.kind in kinds[kind]
                    and (keep is None or keep(e)) and all(w in known for w in e.name.split("-"))]
            if not said:
                raise VirbotError(f"{{{kind} names}}: nothing of that kind to say", where, line)
            return "(" + " | ".join(said) + ")"
        if kind in kinds and name is None and chosen is None:
            if not aliases[kind]:
                raise VirbotError(f"{{{kind}}}: the vocabulary has nothing to say for it", where, line)
            return "(" + " | ".join(aliases[kind]) + ")"
        if kind == "verb" and name:
            verb_words = [" ".join(k) for k, v in lexicon.phrases.items() if v == ("verb", name)]
            if not verb_words:
                raise VirbotError(f"{{verb {name}}}: the lexicon has no verb {name!r}", where, line)
            return "(" + " | ".join(_pick(verb_words, chosen, f"a word of [verbs.{name}]", where, line, known)) + ")"
        if kind == "ignore" and name is None and chosen is not None:
            # fillers: what the reader drops, hesitations ("uh") included
            ignored = [" ".join(k) for k, v in lexicon.phrases.items() if v[0] in ("ignore", "hesitation")]
            return "(" + " | ".join(_pick(ignored, chosen, "in the lexicon's ignore or hesitation list", where, line,
                                          known)) + ")"
        raise VirbotError(f"unknown field {m.group(0)!r} (fields: {{objects}} {{places}} {{furniture}} "
                          "{people} {robot}, each also as {objects names}; {verb NAME} {verb NAME: w | w} "
                          "{ignore: w | w})", where, line)

    out: list[str] = []
    for i, raw in enumerate(read_text(template).splitlines(), 1):
        if raw.lstrip().startswith("//"):
            continue
        out.append(_FIELD.sub(partial(fill, line=i), raw))
    text = "\n".join(out) + "\n"
    if not text.startswith("#JSGF"):
        raise VirbotError("a JSGF grammar must start with #JSGF V1.0;", where, 1)
    unsayable = sorted({w for w in re.findall(r"(?<![<\w])[a-z][a-z']*(?![\w>])", _jsgf_body(text))
                        if w not in known})
    if unsayable:
        raise VirbotError(f"the pronouncing dictionary cannot say {unsayable[0]!r}", where,
                          _line_with(template, unsayable[0]))
    return Grammar(text, aliases, tuple(dict.fromkeys(left_out)), _slot_phrases(text, vocabulary, kinds, keep))


def _sayable_aliases(vocabulary: Vocabulary, kinds: dict[str, tuple[str, ...]],
                     keep: Callable[[Entry], bool] | None,
                     known: frozenset[str]) -> tuple[dict[str, tuple[str, ...]], list[str]]:
    """Field -> the aliases (without "the") the dictionary can say, and those it cannot."""
    aliases: dict[str, tuple[str, ...]] = {}
    left_out: list[str] = []
    for field, ks in kinds.items():
        said: dict[str, None] = {}
        for entry in vocabulary:
            if entry.kind not in ks or (keep is not None and not keep(entry)):
                continue
            for alias in entry.aliases:
                alias = alias[4:] if alias.startswith("the ") else alias
                if all(w in known for w in alias.split()):
                    said.setdefault(alias)
                else:
                    left_out.append(alias)
        aliases[field] = tuple(said)
    return aliases, left_out


def _slot_phrases(text: str, vocabulary: Vocabulary, kinds: dict[str, tuple[str, ...]],
                  keep: Callable[[Entry], bool] | None) -> dict[str, tuple[str, ...]]:
    """Field -> every name or alias of that kind the filled grammar ``text`` says."""
    body = " " + " ".join(re.findall(r"[a-z][a-z']*", _jsgf_body(text))) + " "
    slots: dict[str, tuple[str, ...]] = {}
    for field, ks in kinds.items():
        if field == "robot":
            continue
        said: dict[str, None] = {}
        for entry in vocabulary:
            if entry.kind in ks and (keep is None or keep(entry)):
                for phrase in (entry.name.replace("-", " "), *entry.aliases):
                    phrase = phrase[4:] if phrase.startswith("the ") else phrase
                    if f" {phrase} " in body:
                        said.setdefault(phrase)
        slots[field] = tuple(said)
    return slots


def _jsgf_body(text: str) -> str:
    """The rule bodies (right of =), where the spoken words are."""
    return "\n".join(part.split("=", 1)[1] for part in text.split(";") if "=" in part)


def _line_with(path: Path, word: str) -> int | None:
    for i, line in enumerate(read_text(path).splitlines(), 1):
        if re.search(rf"\b{re.escape(word)}\b", line):
            return i
    return None


def _pick(allowed: Sequence[str], chosen: str | None, what: str, where: str, line: int,
          known: frozenset[str]) -> list[str]:
    if chosen is None:
        return [w for w in allowed if all(x in known for x in w.split())]
    picked = [words(w) for w in chosen.split("|") if w.strip()]
    for w in picked:
        if w not in allowed:
            raise VirbotError(f"{w!r} is not {what}", where, line)
    return picked
