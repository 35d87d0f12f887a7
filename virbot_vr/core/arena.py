"""A RoboCup@Home arena's published word lists, read into a scene's vocabulary.

Since 2024 each competition publishes its arena in markdown tables (the layout of
RoboCupAtHome/<City><Year>): ``maps/room_names.md``, ``maps/location_names.md`` (locations, a
``(p)`` after a placement, and the class of objects usually found there), ``names/names.md``
and ``objects/objects.md`` (``# Class drinks (drink)`` headings over tables of objects).
:func:`read_arena` reads such a folder, with every mistake at its file and line, and
:func:`vocabulary_text` writes it as a scene's ``vocabulary.toml``: one vocabulary per scene,
so an arena's "cabinet" never meets the kitchen's.
"""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from .errors import VirbotError
from .files import display, read_text
from .vocabulary import OBJECT_CLASS, words

FILES = {"rooms": "maps/room_names.md", "locations": "maps/location_names.md",
         "names": "names/names.md", "objects": "objects/objects.md"}
"""The files of an arena folder, by what they list."""
QUESTIONS = ("questions/questions.md", "questions.md")
"""Where an arena's quiz questions may be (the competitions publish one or the other): optional."""
PLACEMENT = "placement"
"""The category of a location objects can be put on (the lists' ``(p)``)."""


@dataclass(frozen=True)
class Word:
    """One thing the arena names: its atom, how it is said, and where the list says so."""

    name: str
    said: tuple[str, ...]
    line: int
    categories: tuple[str, ...] = ()


@dataclass(frozen=True)
class Arena:
    """The arena's words, each list in the published order."""

    folder: Path
    rooms: tuple[Word, ...]
    locations: tuple[Word, ...]
    names: tuple[Word, ...]
    classes: tuple[Word, ...]
    """Object classes, named by the plural (``drinks``), said in the singular too."""
    objects: tuple[Word, ...]
    """Objects, each once (under the first class that lists it); its category is its class."""
    questions: tuple[Quiz, ...] = ()
    """The quiz questions people ask at this competition, with their answers (none listed: none)."""


@dataclass(frozen=True)
class Quiz:
    """One question of the arena's quiz list and the answer it publishes."""

    question: str
    answer: str
    line: int


def atom(text: str) -> str:
    """The canonical atom of a listed name: accents dropped, lower-case, hyphen-joined
    ("TV table" -> tv-table, "ice_tea" -> ice-tea, "Gabriëlle" -> gabrielle)."""
    plain = unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode()
    return "-".join(re.sub(r"[^a-z0-9]+", " ", plain.lower()).split())


def _said(text: str) -> tuple[str, ...]:
    """How a listed name is said: its words (underscores are spaces), and the same without
    accents (a recogniser or a keyboard may drop them)."""
    spoken = words(text.replace("_", " "))
    return tuple(dict.fromkeys([spoken, " ".join(atom(text).split("-"))]))


def read_arena(folder: Path) -> Arena:
    """Read an arena folder; a missing file, an empty list or a row that names nothing is an
    error at its file and line."""
    if not folder.is_dir():
        raise VirbotError(f"no arena folder {display(folder)}")
    for what, file in FILES.items():
        if not (folder / file).is_file():
            raise VirbotError(f"an arena folder needs {file} (its {what}); see docs/gpsr.md",
                              display(folder / file))
    rooms = [Word(atom(n), _said(n), line, ("room",)) for line, n, _ in _rows(folder / FILES["rooms"], 1)]
    locations = [_location(folder / FILES["locations"], line, cells) for line, _, cells in
                 _rows(folder / FILES["locations"], 2)]
    names = [Word(atom(n), _said(n), line, ("person",)) for line, n, _ in _rows(folder / FILES["names"], 1)]
    classes, objects = _objects(folder / FILES["objects"])
    arena = Arena(folder, _unique(rooms), _unique(locations), _unique(names), tuple(classes), _unique(objects),
                  _questions(folder))
    _no_clashes(arena)
    return arena


_ROW = re.compile(r"^\s*\|(.*)\|?\s*$")
_RULE = re.compile(r"^[\s|:-]+$")


def _rows(path: Path, column: int) -> list[tuple[int, str, list[str]]]:
    """(line, the name in ``column`` (1-based), all cells) of each body row of the file's
    markdown table; the header and its rule line are skipped."""
    out: list[tuple[int, str, list[str]]] = []
    header_seen = False
    for line_no, line in enumerate(read_text(path).splitlines(), 1):
        m = _ROW.match(line)
        if not m or _RULE.match(line):
            continue
        cells = [c.strip() for c in m.group(1).rstrip("|").split("|")]
        if not header_seen:
            header_seen = True
            continue
        name = cells[column - 1] if len(cells) >= column else ""
        if name and name != "-":
            out.append((line_no, name, cells))
    if not out:
        raise VirbotError("no rows in the table (expected | Name | rows under a header)", display(path))
    return out


def _location(path: Path, line: int, cells: list[str]) -> Word | None:
    """A row of the locations table: | number | name (p) | object class |."""
    text = cells[1]
    placement = text.endswith("(p)")
    name = text.removesuffix("(p)").strip()
    if not atom(name):
        raise VirbotError(f"location {text!r} has no name", display(path), line)
    holds = atom(cells[2]) if len(cells) > 2 and cells[2] else ""
    categories = ("furniture", *([PLACEMENT] if placement else []), *([f"stores-{holds}"] if holds else []))
    return Word(atom(name), _said(name), line, categories)


_CLASS = re.compile(r"^#\s*Class\s+(\S+)\s*\((\S+)\)\s*$", re.I)
_OBJECT = re.compile(r"^\s*\|\s*([^|]+?)\s*\|")


def _objects(path: Path) -> tuple[list[Word], list[Word]]:
    """``# Class drinks (drink)`` headings, each over a table of | object | image | rows."""
    classes: list[Word] = []
    objects: list[Word] = []
    current: Word | None = None
    for line_no, line in enumerate(read_text(path).splitlines(), 1):
        if line.startswith("#"):
            m = _CLASS.match(line)
            if not m:
                raise VirbotError("expected a heading '# Class PLURAL (SINGULAR)'", display(path), line_no)
            plural, one = m.groups()
            current = Word(atom(plural), (*_said(plural), *_said(one)), line_no, (OBJECT_CLASS,))
            classes.append(current)
            continue
        m = _OBJECT.match(line)
        if not m or _RULE.match(line) or m.group(1).lower() in ("objectname", "object", "name"):
            continue
        if current is None:
            raise VirbotError("an object before any '# Class' heading", display(path), line_no)
        objects.append(Word(atom(m.group(1)), _said(m.group(1)), line_no, (current.name,)))
    if not objects:
        raise VirbotError("no objects (expected '# Class' headings over tables of objects)", display(path))
    return classes, objects


def _questions(folder: Path) -> tuple[Quiz, ...]:
    """The quiz list: ``Q: ...`` / ``A: ...`` line pairs (Eindhoven2024) or a | Questions |
    Answer | table (Salvador2025). A question without its answer is an error at its line."""
    path = next((folder / f for f in QUESTIONS if (folder / f).is_file()), None)
    if path is None:
        return ()
    out: list[Quiz] = []
    pending: tuple[int, str] | None = None
    for line_no, line in enumerate(read_text(path).splitlines(), 1):
        text = line.strip()
        if text[:2].upper() == "Q:":
            if pending:
                raise VirbotError("a question with no 'A:' line after it", display(path), pending[0])
            pending = (line_no, text[2:].strip())
        elif text[:2].upper() == "A:":
            if pending is None:
                raise VirbotError("an answer with no 'Q:' line before it", display(path), line_no)
            out.append(Quiz(pending[1], text[2:].strip(), pending[0]))
            pending = None
        elif (m := _ROW.match(line)) and not _RULE.match(line):
            cells = [c.strip() for c in m.group(1).rstrip("|").split("|")]
            if len(cells) >= 2 and cells[0] and cells[0].lower() not in ("question", "questions"):
                out.append(Quiz(cells[0], cells[1], line_no))
    if pending:
        raise VirbotError("a question with no 'A:' line after it", display(path), pending[0])
    return tuple(out)


def _unique(ws: Sequence[Word | None]) -> tuple[Word, ...]:
    """The list without repeats (a published list may name someone twice)."""
    seen: dict[str, Word] = {}
    for w in ws:
        if w is not None:
            seen.setdefault(w.name, w)
    return tuple(seen.values())


def _no_clashes(arena: Arena) -> None:
    """Two kinds of thing under one name would make a command ambiguous: an error at the
    second one's line."""
    first: dict[str, str] = {}
    for what, file in (("rooms", "rooms"), ("locations", "locations"), ("names", "names"),
                       ("classes", "objects"), ("objects", "objects")):
        for w in getattr(arena, what):
            if w.name in first and first[w.name] != what:
                raise VirbotError(f"{w.name!r} is both one of the {first[w.name]} and one of the {what}",
                                  display(arena.folder / FILES[file]), w.line)
            first.setdefault(w.name, what)


def vocabulary_text(arena: Arena) -> str:
    """The arena as a scene's vocabulary.toml (sections as :mod:`.vocabulary` reads them)."""
    def entry(w: Word) -> str:
        aliases = [s for s in w.said if s != " ".join(w.name.split("-"))]
        return (f"{w.name} = {{ aliases = [{', '.join(_q(a) for a in aliases)}], "
                f"categories = [{', '.join(_q(c) for c in w.categories)}] }}")
    lines = [f"# Imported from {arena.folder.name} by `virbot import-arena` (docs/gpsr.md). Edit the",
             "# published lists and import again rather than editing this file.", "",
             "[rooms]", *(entry(w) for w in arena.rooms), "",
             "[furniture]", *(entry(w) for w in arena.locations), "",
             "[objects]", *(entry(w) for w in arena.classes), *(entry(w) for w in arena.objects), "",
             "[people]", *(entry(w) for w in arena.names), "",
             "[robot]", 'robot = { aliases = ["the robot", "yourself"], categories = ["robot", "agent"], '
             'hands = "robot-hand" }', ""]
    return "\n".join(lines)


def _q(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def import_arena(folder: Path, out: Path) -> Arena:
    """Read ``folder`` and write the scene ``out`` (its vocabulary.toml); returns the arena."""
    arena = read_arena(folder)
    out.mkdir(parents=True, exist_ok=True)
    (out / "vocabulary.toml").write_text(vocabulary_text(arena), encoding="utf-8")
    return arena
