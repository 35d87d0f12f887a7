"""The house vocabulary: canonical names, their kinds, aliases and categories.

Language, the scene, scripts and the planner all name things the same way: by the canonical
atom (``coffee-table``). The vocabulary file says how people and recognisers say them.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from types import MappingProxyType

from .english import singular
from .errors import VirbotError
from .files import display, line_of, load_toml, read_text, scene_dir


class Kind(StrEnum):
    """What a vocabulary entry is: the section of the vocabulary file that defines it."""

    ROOM = "room"
    FURNITURE = "furniture"
    OBJECT = "object"
    """A thing a hand can carry."""
    PERSON = "person"
    ROBOT = "robot"
    GESTURE = "gesture"
    """A GPSR gesture ("the person waving"): it names whoever makes it."""


class Role(StrEnum):
    """What a command does with a thing it names, whatever the thing's :class:`Kind`.

    Language fills a CD's slots by it, fusion matches a gesture to a NIL slot by it, and the
    planner's rules receive it (``(is (name chair) (role object))``): one taxonomy, so a
    word the reader takes for something moved is something moved for fusion and the plan."""

    OBJECT = "object"
    """Something moved, fetched or handed over: objects, and furniture in the category
    :data:`MOVABLE` (a chair is pushed)."""
    PLACE = "place"
    """Where to go or to put things: rooms and the other furniture."""
    PERSON = "person"
    """Someone to give to, go with or speak to: people, the robot, a gesture."""


MOVABLE = "movable"
"""The category of furniture that a command can move, as it moves an object."""

USER = "user"
"""Whoever speaks to the robot when no name is said (the ``me`` of "bring me the mug"): in
no vocabulary. A scene may place them (``[people]`` and ``[start]`` entries ``user``: an
arena's operator), and the planner takes them for a person."""

ROLE_OF_KIND = MappingProxyType({Kind.ROOM: Role.PLACE, Kind.FURNITURE: Role.PLACE, Kind.OBJECT: Role.OBJECT,
                                 Kind.PERSON: Role.PERSON, Kind.ROBOT: Role.PERSON, Kind.GESTURE: Role.PERSON})
"""Each kind's role, unless the entry's categories say otherwise (:data:`MOVABLE`)."""

KINDS = {"rooms": Kind.ROOM, "furniture": Kind.FURNITURE, "objects": Kind.OBJECT, "people": Kind.PERSON,
         "robot": Kind.ROBOT}
"""Vocabulary file section -> the kind of its entries."""
PLACE_KINDS = frozenset({Kind.ROOM, Kind.FURNITURE})
_NAME = re.compile(r"^[a-z][a-z0-9]*(-[a-z0-9]+)*$")
_ENTRY_KEYS = {"aliases", "categories", "hands"}


@dataclass(frozen=True)
class Entry:
    """One thing of the house."""

    name: str
    kind: Kind
    aliases: tuple[str, ...]
    """Every way to say it, lower-case words separated by single spaces."""
    categories: frozenset[str]
    hands: str
    """The atom for this agent's hands as GRASP's TO names them (robot-hand, mother-hands)."""

    @property
    def is_place(self) -> bool:
        return self.kind in PLACE_KINDS

    @property
    def spoken(self) -> str:
        """How the robot names it in a sentence: "the father" (the vocabulary says "the
        father"), a person's own name capitalised ("John"), "the coffee table"."""
        said = " ".join(self.name.split("-"))
        if self.kind == Kind.PERSON and f"the {said}" not in self.aliases:
            return said.title()
        return f"the {said}"

    @property
    def role(self) -> Role:
        """What a command does with it: its kind's role, or OBJECT for movable furniture."""
        return Role.OBJECT if MOVABLE in self.categories else ROLE_OF_KIND[self.kind]

    @property
    def roles(self) -> tuple[Role, ...]:
        """Every role a gesture at it may fill: a movable furniture item is moved, and also
        gone to and put things on ("go there" at the chair)."""
        return (self.role, Role.PLACE) if self.role != ROLE_OF_KIND[self.kind] else (self.role,)


@dataclass(frozen=True)
class Vocabulary:
    entries: Mapping[str, Entry]
    _kinds: Mapping[str, Kind] = field(init=False, repr=False, compare=False)
    _roles: Mapping[str, Role] = field(init=False, repr=False, compare=False)
    """Each name's kind and role, worked out once: the reader asks tens of thousands a second."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "_kinds", {name: e.kind for name, e in self.entries.items()})
        object.__setattr__(self, "_roles", {name: e.role for name, e in self.entries.items()})

    def __contains__(self, name: object) -> bool:
        return name in self.entries

    def __getitem__(self, name: str) -> Entry:
        return self.entries[name]

    def __iter__(self) -> Iterator[Entry]:
        return iter(self.entries.values())

    def kind(self, name: str) -> Kind | None:
        """What the entry is (its vocabulary section); None for a name the house lacks."""
        return self._kinds.get(name)

    def role(self, name: str) -> Role | None:
        """What a command does with the thing (:class:`Role`); None for a name the house lacks."""
        return self._roles.get(name)

    def of_kind(self, kind: str) -> tuple[Entry, ...]:
        return tuple(e for e in self.entries.values() if e.kind == kind)

    def kept_in(self, name: str) -> tuple[str, ...]:
        """Where a thing is kept: the furniture whose ``stores-C`` categories name one of the
        thing's, those naming more of them first (the fridge keeps drinks and ingredients)."""
        entry = self.entries.get(name)
        if entry is None:
            return ()
        wanted = {f"stores-{c}" for c in entry.categories}
        score = {n: len(wanted & e.categories) for n, e in self.entries.items() if e.kind == Kind.FURNITURE}
        return tuple(n for n in sorted(score, key=lambda n: -score[n]) if score[n])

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
        hands = f"{name}-hands" if kind in (Kind.PERSON, Kind.ROBOT) else ""
    return Entry(name, Kind(kind), tuple(said), frozenset(categories) | {str(kind)}, hands)


def load_vocabulary(path: Path | None = None) -> Vocabulary:
    """Read and check a vocabulary file; mistakes name the file and the entry's line."""
    path = path or scene_dir() / "vocabulary.toml"
    data, lines = load_toml(path)
    where = display(path)
    entries: dict[str, Entry] = {}
    said_by: dict[str, str] = {}
    for section, table in data.items():
        fail = _section_errors(where, lines, section)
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


def _section_errors(where: str, lines: list[str], section: str) -> Callable[..., VirbotError]:
    """The ``fail`` of one vocabulary section: an error at the section's line, or at the line
    of ``key`` inside it."""
    def fail(msg: str, key: str | None = None) -> VirbotError:
        return VirbotError(msg, where, line_of(lines, key or section, None if key is None else section))
    return fail


# ------------------------------------------------------------------ a second lexicon: GPSR

GPSR_FILES = ("Locations.xml", "Names.xml", "Objects.xml", "Gestures.xml")
OBJECT_CLASS = "object-class"
"""The category of an entry that names a class of objects ("the drinks", "the cutlery")."""


def load_gpsr_vocabulary(folder: Path) -> Vocabulary:
    """The arena vocabulary of a RoboCup@Home GPSR command generator (GPSRCmdGen's
    Locations.xml, Names.xml, Objects.xml and Gestures.xml in ``folder``), as entries to
    :meth:`Vocabulary.merged` into a scene's vocabulary.

    - rooms are kind room; their locations kind furniture, in the categories ``in-ROOM``
      and ``beacon`` / ``placement`` as the file marks them;
    - objects are kind object, in the category of their class (``drinks``, ``cutlery``);
    - each class is itself an entry of kind object in the category ``object-class``, so
      "bring me the drinks" reads like "bring me the coke": the CD's OBJECT is the class
      atom, meaning any one thing of that class (scripts and the planner pick the member
      with :meth:`Vocabulary.in_category`). A deictic ("that") stays NIL instead: there
      fusion must find *the* thing meant. A class whose name ends in -s is said in the
      singular too ("a drink"); a name the house already has (``food``) keeps the house's
      meaning and gains the class's members' category;
    - names are kind person, in the category of their gender (``female``, ``male``; a name
      listed for both is in both);
    - gestures are kind gesture: in a GPSR command a gesture ("the person waving") always
      picks out a person, and language reads it as a person mention.

    Canonical names are the file's names lower-case and hyphen-joined (``storage-table``).
    Mistakes name the file and line.
    """
    entries: dict[str, Entry] = {}
    where_defined: dict[str, str] = {}
    for file in GPSR_FILES:
        path = folder / file
        root, line = _read_xml(path)
        where = display(path)
        add = _gpsr_adder(entries, where_defined, where, line)
        _add_gpsr_file(file, root, add, _root_check(root, where, line))
    return Vocabulary(MappingProxyType(entries))


_Lines = Callable[[ET.Element], int | None]
"""An element's line in its file (:func:`_read_xml`)."""


def _gpsr_adder(entries: dict[str, Entry], where_defined: dict[str, str], where: str,
                line: _Lines) -> Callable[..., str]:
    """The ``add`` of one GPSR file (``where``): an entry into ``entries``, merged with one of
    the same name and kind from an earlier file; returns the entry's name."""
    def add(element: ET.Element, text: str | None, kind: str, categories: Iterable[str] = (),
            aliases: Iterable[str] = ()) -> str:
        if not text or not text.strip():
            raise VirbotError(f"<{element.tag}> without a name", where, line(element))
        name = "-".join(words(text).split())
        if not _NAME.match(name):
            raise VirbotError(f"name {text!r} does not make a lower-case, hyphen-joined atom",
                              where, line(element))
        old = entries.get(name)
        if old is not None and old.kind != kind:
            raise VirbotError(f"{name!r} is a {kind} here and a {old.kind} in {where_defined[name]}",
                              where, line(element))
        new = make_entry(name, kind, aliases, categories)
        if old is not None:
            new = Entry(name, old.kind, tuple(dict.fromkeys(old.aliases + new.aliases)),
                        old.categories | new.categories, old.hands)
        entries[name] = new
        where_defined.setdefault(name, f"{where}:{line(element)}")
        return name
    return add


def _root_check(root: ET.Element, where: str, line: _Lines) -> Callable[[str], None]:
    """The ``expect`` of one GPSR file: its root element must be the tag given."""
    def expect(tag: str) -> None:
        if root.tag != tag:
            raise VirbotError(f"expected <{tag}> as the root element, not <{root.tag}>",
                              where, line(root))
    return expect


def _add_gpsr_file(file: str, root: ET.Element, add: Callable[..., str], expect: Callable[[str], None]) -> None:
    """The entries of one GPSR file (``add`` each; ``expect`` its root element)."""
    if file == "Locations.xml":
        expect("rooms")
        for room in root.iter("room"):
            name = add(room, room.get("name"), "room", ["room"])
            for loc in room.iter("location"):
                marks = [m for m, attr in (("beacon", "isBeacon"), ("placement", "isPlacement"))
                         if loc.get(attr, "").lower() == "true"]
                add(loc, loc.get("name"), "furniture", ["furniture", f"in-{name}", *marks])
    elif file == "Objects.xml":
        expect("categories")
        for category in root.iter("category"):
            text = category.get("name") or ""
            one = singular(text)
            name = add(category, text, "object", [OBJECT_CLASS], [one] if one != text else [])
            for obj in category.iter("object"):
                add(obj, obj.get("name"), "object", [name])
    elif file == "Names.xml":
        expect("names")
        for person in root.iter("name"):
            gender = (person.get("gender") or "").strip().lower()
            add(person, person.text, "person", ["person", *([gender] if gender else [])])
    else:
        expect("gestures")
        for gesture in root.iter("gesture"):
            add(gesture, gesture.get("name"), "gesture", ["gesture"])


_START_TAG = re.compile(r"<([A-Za-z_][\w.-]*)")
_COMMENT = re.compile(r"<!--.*?-->|<!\[CDATA\[.*?\]\]>", re.S)


def _read_xml(path: Path) -> tuple[ET.Element, Callable[[ET.Element], int | None]]:
    """The parsed file and a function giving an element's line (xml.etree keeps none: the
    start tags are found in the text, comments blanked out, in document order)."""
    text = read_text(path)
    try:
        root = ET.fromstring(text)
    except ET.ParseError as e:
        line, column = e.position
        raise VirbotError(f"XML syntax: {str(e).split(':')[0]}", display(path), line, column + 1) from None
    blank = _COMMENT.sub(lambda m: re.sub(r"[^\n]", " ", m.group(0)), text)
    starts = [(m.group(1), blank.count("\n", 0, m.start()) + 1) for m in _START_TAG.finditer(blank)]
    lines: dict[int, int] = {}
    if [t for t, _ in starts] == [e.tag for e in root.iter()]:
        lines = {id(e): n for e, (_, n) in zip(root.iter(), starts)}
    return root, lambda element: lines.get(id(element))
