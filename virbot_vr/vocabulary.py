"""The house vocabulary: canonical names, their kinds, aliases and categories.

Language, the scene, scripts and the planner all name things the same way: by the canonical
atom (``coffee-table``). The vocabulary file says how people and recognisers say them.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

from .errors import VirbotError
from .files import display, load_toml, line_of, scene_dir

KINDS = {"rooms": "room", "furniture": "furniture", "objects": "object", "people": "person",
         "robot": "robot"}
PLACE_KINDS = frozenset({"room", "furniture"})
_NAME = re.compile(r"^[a-z][a-z0-9]*(-[a-z0-9]+)*$")
_ENTRY_KEYS = {"aliases", "categories", "hands"}


@dataclass(frozen=True)
class Entry:
    """One thing of the house."""

    name: str
    kind: str
    """room, furniture, object, person or robot."""
    aliases: tuple[str, ...]
    """Every way to say it, lower-case words separated by single spaces."""
    categories: frozenset[str]
    hands: str
    """The atom for this agent's hands as GRASP's TO names them (robot-hand, mother-hands)."""

    @property
    def is_place(self) -> bool:
        return self.kind in PLACE_KINDS


@dataclass(frozen=True)
class Vocabulary:
    entries: Mapping[str, Entry]

    def __contains__(self, name: object) -> bool:
        return name in self.entries

    def __getitem__(self, name: str) -> Entry:
        return self.entries[name]

    def __iter__(self):
        return iter(self.entries.values())

    def kind(self, name: str) -> str | None:
        entry = self.entries.get(name)
        return entry.kind if entry else None

    def of_kind(self, kind: str) -> tuple[Entry, ...]:
        return tuple(e for e in self.entries.values() if e.kind == kind)

    def in_category(self, name: str, category: str) -> bool:
        entry = self.entries.get(name)
        return entry is not None and (category in entry.categories or entry.kind == category)

    def merged(self, other: Vocabulary) -> Vocabulary:
        """This vocabulary plus another's new entries (a second lexicon, such as GPSR's);
        entries already here keep their meaning, the other's aliases are added."""
        out = dict(self.entries)
        for name, e in other.entries.items():
            mine = out.get(name)
            if mine is None:
                out[name] = e
            else:
                extra = tuple(a for a in e.aliases if a not in mine.aliases)
                out[name] = Entry(name, mine.kind, mine.aliases + extra,
                                  mine.categories | e.categories, mine.hands)
        return Vocabulary(MappingProxyType(out))


def words(text: str) -> str:
    """The canonical spelling of a phrase: lower-case words separated by single spaces."""
    return " ".join(text.lower().replace("-", " ").split())


def make_entry(name: str, kind: str, aliases: Iterable[str] = (),
               categories: Iterable[str] = (), hands: str | None = None) -> Entry:
    said = dict.fromkeys([words(name), *(words(a) for a in aliases)])
    if hands is None:
        hands = f"{name}-hands" if kind in ("person", "robot") else ""
    return Entry(name, kind, tuple(said), frozenset(categories) | {kind}, hands)


def load_vocabulary(path: Path | None = None) -> Vocabulary:
    """Read and check a vocabulary file; mistakes name the file and the entry's line."""
    path = path or scene_dir() / "vocabulary.toml"
    data, lines = load_toml(path)
    where = display(path)
    entries: dict[str, Entry] = {}
    said_by: dict[str, str] = {}
    for section, table in data.items():
        def fail(msg: str, key: str | None = None) -> VirbotError:
            return VirbotError(msg, where, line_of(lines, key or section, None if key is None else section))
        if section not in KINDS:
            raise fail(f"unknown section [{section}] (sections: {', '.join(KINDS)})")
        if not isinstance(table, dict):
            raise fail(f"[{section}] must be a table of entries")
        for name, spec in table.items():
            if not _NAME.match(name):
                raise fail(f"name {name!r} is not a lower-case, hyphen-joined atom", name)
            if name in entries:
                raise fail(f"{name!r} is defined twice", name)
            if not isinstance(spec, dict):
                raise fail(f"{name}: expected {{ aliases = [...], categories = [...] }}", name)
            unknown = set(spec) - _ENTRY_KEYS
            if unknown:
                raise fail(f"{name}: unknown field {sorted(unknown)[0]!r} (fields: aliases, categories, hands)", name)
            lists = {k: spec.get(k, []) for k in ("aliases", "categories")}
            for k, v in lists.items():
                if not isinstance(v, list) or not all(isinstance(x, str) and x.strip() for x in v):
                    raise fail(f"{name}: {k} must be a list of non-empty strings", name)
            hands = spec.get("hands")
            if hands is not None and not (isinstance(hands, str) and _NAME.match(hands)):
                raise fail(f"{name}: hands must be an atom", name)
            entry = make_entry(name, KINDS[section], lists["aliases"], lists["categories"], hands)
            for alias in entry.aliases:
                other = said_by.setdefault(alias, name)
                if other != name:
                    raise fail(f"alias {alias!r} of {name} already names {other}", name)
            entries[name] = entry
    for required in ("robot",):
        if required not in entries:
            raise VirbotError(f"the vocabulary must define {required!r}", where, 1)
    return Vocabulary(MappingProxyType(entries))
