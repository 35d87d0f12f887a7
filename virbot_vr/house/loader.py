"""Reading ``scene.toml`` into a :class:`~.scene.Scene`, every entry checked: a mistake names
the file and the line of its entry.

Furniture shapes (table, chair, sofa, cabinet...) are generated here from their parameters
into the primitives of :mod:`.model`; :func:`house_extent` reads the [house] table alone for
the trajectory importers.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from datetime import datetime
from pathlib import Path
from types import MappingProxyType
from typing import Any

import networkx as nx

from ..core.errors import VirbotError
from ..core.files import data_path, display, finite_number, is_plain_name, line_of, load_toml, scene_dir
from ..core.geometry import Pose, yaw_quat
from ..core.vocabulary import OBJECT_CLASS, USER, Vocabulary, load_vocabulary
from .model import (
    Avatar,
    Camera,
    Clothing,
    Colour,
    DoorSpec,
    Kind,
    Lights,
    Part,
    PerceptionParams,
    Person,
    PhysicsParams,
    Place,
    Placed,
    RobotSpec,
    Room,
    Start,
    Vec3,
    Wall,
    top_under,
    world_box,
)
from .people import COLOUR_RGB, atoms
from .scene import Scene

MAX_HOUSE_M = 100.0
"""The longest side a house may have (metres): a flat is 10-20 m, a RoboCup@Home arena about
10 m, a large office floor 100 m. The robot's floor map is a 0.1 m grid over the house, so
100 m is a million cells (a few MB); 5,000 m would be 2.5 billion, and 1e300 m no grid at all."""
SHAPES = ("box", "cylinder", "table", "chair", "sofa", "cabinet", "parts")


# -------------------------------------------------------------------------------- shapes

def _shape_parts(shape: str, size: Vec3, colour: Colour, spec: dict[str, Any],
                 fail: Any) -> tuple[tuple[Part, ...], tuple[float, ...]]:
    """The primitives of a furniture shape, generated from its parameters."""
    w, d, h = size

    def box(c: Sequence[float], s: Sequence[float], col: Colour = colour) -> Part:
        return Part("box", tuple(float(v) for v in c), tuple(float(v) for v in s), col)  # type: ignore[arg-type]

    if shape == "box":
        return (box((0, 0, h / 2), size),), ()
    if shape == "cylinder":
        return (Part("cylinder", (0.0, 0.0, h / 2), size, colour),), ()
    if shape == "table":
        top, leg = _num(spec, "top", 0.04, fail), _num(spec, "leg", 0.06, fail)
        parts = [box((0, 0, h - top / 2), (w, d, top))]
        for sx in (-1, 1):
            for sy in (-1, 1):
                parts.append(box((sx * (w / 2 - leg), sy * (d / 2 - leg), (h - top) / 2), (leg, leg, h - top)))
        return tuple(parts), ()
    if shape == "chair":
        seat = _num(spec, "seat_height", 0.45, fail)
        parts = [box((0, 0, seat - 0.025), (w, d, 0.05)),
                 box((0, d / 2 - 0.025, (seat + h) / 2), (w, 0.05, h - seat))]
        for sx in (-1, 1):
            for sy in (-1, 1):
                parts.append(box((sx * (w / 2 - 0.03), sy * (d / 2 - 0.03), (seat - 0.05) / 2),
                                 (0.04, 0.04, seat - 0.05)))
        return tuple(parts), ()
    if shape == "sofa":
        seat, back, arm = (_num(spec, k, v, fail) for k, v in (("seat_height", 0.45), ("back", 0.2), ("arm", 0.15)))
        return (box((0, back / 2, seat / 2), (w - 2 * arm, d - back, seat)),
                box((0, d / 2 - back / 2, h / 2), (w, back, h)),
                box((-(w - arm) / 2, -back / 2, seat + 0.1), (arm, d - back, seat + 0.2)),
                box(((w - arm) / 2, -back / 2, seat + 0.1), (arm, d - back, seat + 0.2))), ()
    if shape == "cabinet":
        t = _num(spec, "wall", 0.03, fail)
        shelves = spec.get("shelves", [])
        if not isinstance(shelves, list) or not all(isinstance(z, (int, float)) and t < z < h - t for z in shelves):
            raise fail(f"shelves must be heights between the floor and the top (0..{h})")
        parts = [box((0, d / 2 - t / 2, h / 2), (w, t, h)),
                 box((-w / 2 + t / 2, 0, h / 2), (t, d, h)), box((w / 2 - t / 2, 0, h / 2), (t, d, h)),
                 box((0, 0, t / 2), (w, d, t)), box((0, 0, h - t / 2), (w, d, t))]
        for z in shelves:
            parts.append(box((0, t / 2, z - 0.01), (w - 2 * t, d - t, 0.02)))
        return tuple(parts), (t, *(float(z) for z in shelves))
    raise AssertionError(shape)


def house_size(house: dict[str, Any], fail: Any) -> tuple[float, float]:
    """The [house] table's size (width along x, depth along y, metres from the origin),
    checked: at least half a metre, at most :data:`MAX_HOUSE_M`."""
    size = _vec(house.get("size"), 2, "house size", fail, 0.5)
    if max(size) > MAX_HOUSE_M:
        raise fail(f"house size {list(size)}: at most {MAX_HOUSE_M:g} m a side")
    return size  # type: ignore[return-value]


def scene_file(name_or_path: str | Path) -> Path:
    """The scene.toml of a scene: a bundled one by name (under scenes/), a scene folder by
    path (an arena written by ``virbot import-arena``), or the file itself."""
    path = Path(name_or_path)
    if path.suffix == ".toml":
        return path
    if _is_folder(name_or_path):
        if not (path / "scene.toml").is_file():
            raise VirbotError(f"no scene.toml in {display(path)} (a scene folder; `virbot import-arena` "
                              "writes one from a layout hint, docs/arenas.md)")
        return path / "scene.toml"
    return scene_dir(str(name_or_path)) / "scene.toml"


def has_scene_file(name_or_path: str | Path) -> bool:
    """Whether a scene has a house to build: a bundled scene always, a folder when it holds
    a scene.toml (``import-arena`` without a layout hint writes the words alone)."""
    path = Path(name_or_path)
    if path.suffix == ".toml":
        return path.is_file()
    return not _is_folder(name_or_path) or (path / "scene.toml").is_file()


def _is_folder(name_or_path: str | Path) -> bool:
    return isinstance(name_or_path, Path) or "/" in str(name_or_path) or str(name_or_path) in (".", "..")


def house_extent(scene: str) -> tuple[float, float, float]:
    """(width, depth, wall height) of a scene's house, from its [house] table alone: the
    importers check every pose against it and need not build the whole scene."""
    path = scene_file(scene)
    data, lines = load_toml(path)
    house = data.get("house")
    if not isinstance(house, dict):
        raise VirbotError("missing table [house]", display(path))
    fail = lambda m: VirbotError(m, display(path), line_of(lines, "size", "house"))  # noqa: E731
    w, d = house_size(house, fail)
    wall = _num(house, "wall_height", 2.3,
                lambda m: VirbotError(m, display(path), line_of(lines, "wall_height", "house")), True)
    return w, d, wall


def _num(spec: dict[str, Any], key: str, default: float | None, fail: Any, positive: bool = False) -> float:
    v = spec.get(key, default)
    if v is None or not finite_number(v) or (positive and v <= 0):
        raise fail(f"{key} must be a {'positive ' if positive else ''}number")
    return float(v)


def _vec(v: Any, n: int, what: str, fail: Any, lo: float | None = None) -> tuple[float, ...]:
    if (not isinstance(v, list) or len(v) != n
            or not all(finite_number(x) for x in v)):
        raise fail(f"{what} must be a list of {n} numbers")
    if lo is not None and any(x < lo for x in v):
        raise fail(f"{what} must not be below {lo}")
    return tuple(float(x) for x in v)


def _vec3(v: Any, what: str, fail: Any, lo: float | None = None) -> Vec3:
    x, y, z = _vec(v, 3, what, fail, lo)
    return x, y, z


# -------------------------------------------------------------------------------- loading

def load_scene(name_or_path: str | Path = "kitchen", vocabulary: Vocabulary | None = None) -> Scene:
    """Read and check a scene (a name, a folder or its scene.toml, as :func:`scene_file`);
    mistakes name the file and the line of the entry."""
    path = scene_file(name_or_path)
    vocab = vocabulary or load_vocabulary(path.parent / "vocabulary.toml")
    return _Loader(path, vocab).scene()


class _Loader:
    def __init__(self, path: Path, vocab: Vocabulary) -> None:
        self.data, self.lines = load_toml(path)
        self.where = display(path)
        self.vocab = vocab

    def fail(self, section: str | None, key: str | None, msg: str) -> VirbotError:
        line = line_of(self.lines, key, section) if key else None
        if line is None and section:
            line = line_of(self.lines, section.split(".")[-1], ".".join(section.split(".")[:-1]) or None)
        return VirbotError(msg, self.where, line)

    def table(self, key: str, parent: dict[str, Any] | None = None) -> dict[str, Any]:
        v = (self.data if parent is None else parent).get(key)
        if not isinstance(v, dict):
            raise self.fail(None, None, f"missing table [{key}]")
        return v

    def fields(self, section: str, name: str, spec: Any, allowed: set[str], required: set[str]) -> dict[str, Any]:
        if not isinstance(spec, dict):
            raise self.fail(section, name, f"{name}: expected a table")
        extra = sorted(set(spec) - allowed)
        if extra:
            raise self.fail(section, name, f"{name}: unknown field {extra[0]!r} (fields: {', '.join(sorted(allowed))})")
        missing = sorted(required - set(spec))
        if missing:
            raise self.fail(section, name, f"{name}: missing field {missing[0]!r}")
        return spec

    def colour(self, v: Any, fail: Any) -> Colour:
        c = _vec(v, 3, "colour", fail, 0.0)
        if max(c) > 1.0:
            raise fail("colour components go from 0 to 1")
        return c  # type: ignore[return-value]

    def scene(self) -> Scene:
        d = self.data
        name = d.get("scene")
        if not isinstance(name, str):
            raise self.fail(None, "scene", "scene must name the scene")
        house = self.table("house")
        hf = lambda m: self.fail("house", None, m)  # noqa: E731
        size = house_size(house, lambda m: self.fail("house", "size", m))
        rooms = self.rooms()
        for room in rooms.values():
            x0, y0, x1, y1 = room.rect
            if x0 < 0 or y0 < 0 or x1 > size[0] or y1 > size[1]:
                raise self.fail("rooms", room.name, f"{room.name}: rect {list(room.rect)} reaches outside the "
                                f"house (size {list(size)}, from [0, 0])")
        walls = self.walls(size)
        kinds = self.kinds()
        furniture = self.placed("furniture", kinds, rooms, {})
        objects = self.placed("objects", kinds, rooms, furniture)
        places, edges = self.places(rooms, furniture)
        people = self.people()
        scene = Scene(
            name=name, source=self.where, size=size,
            wall_height=_num(house, "wall_height", 2.3, hf, True),
            wall_thickness=_num(house, "wall_thickness", 0.1, hf, True),
            floor_colour=self.colour(house.get("floor_colour", [0.6, 0.5, 0.4]), hf),
            wall_colour=self.colour(house.get("wall_colour", [0.9, 0.9, 0.9]), hf),
            rooms=tuple(rooms.values()), walls=walls, kinds=MappingProxyType(kinds),
            furniture=MappingProxyType(furniture), objects=MappingProxyType(objects),
            places=MappingProxyType(places), edges=edges, cameras=MappingProxyType(self.cameras()),
            people=MappingProxyType(people), avatar=self.avatar(), robot=self.robot(),
            start=MappingProxyType(self.start(places, people)), perception=self.perception(),
            lights=self.lights(), physics=self.physics(), clock=self.clock(), quiz=self.quiz(),
            scripts=self.scripts())
        return scene

    def clock(self) -> datetime | None:
        """``[clock] start = "2026-07-15T10:00:00"``: when the scene starts; none, no clock."""
        c = self.data.get("clock")
        if c is None:
            return None
        spec = self.fields("clock", "clock", c, {"start"}, {"start"})
        try:
            return datetime.fromisoformat(str(spec["start"]))
        except ValueError:
            raise self.fail("clock", "start", f"clock: start {spec['start']!r} is no date and time "
                            "(e.g. \"2026-07-15T10:00:00\")") from None

    def quiz(self) -> tuple[tuple[str, str], ...]:
        """``[[quiz]]`` tables of ``question`` and ``answer``: what the robot can answer."""
        items = self.data.get("quiz", [])
        if not isinstance(items, list):
            raise self.fail(None, "quiz", "quiz: expected [[quiz]] tables of question and answer")
        out = []
        for q in items:
            if not (isinstance(q, dict) and set(q) == {"question", "answer"}
                    and all(isinstance(v, str) and v.strip() for v in q.values())):
                raise self.fail(None, "quiz", "quiz: each [[quiz]] has a question and an answer, both words")
            out.append((q["question"], q["answer"]))
        return tuple(out)

    def scripts(self) -> tuple[str, ...]:
        """The Schank scripts the scene uses (``scripts = [...]``: names of the data root's
        scripts_cd/NAME.cd), in the order named; none when the scene names none."""
        names = self.data.get("scripts", [])
        f = lambda m: self.fail(None, "scripts", m)  # noqa: E731
        if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
            raise f("scripts must be a list of script names (scripts_cd/NAME.cd)")
        folder = data_path("scripts_cd")
        known = sorted(p.stem for p in folder.glob("*.cd")) if folder.is_dir() else []
        for n in names:
            if not is_plain_name(n) or n not in known:
                raise f(f"unknown script {n!r} (scripts_cd/ has: {', '.join(known) or 'none'})")
        twice = next((n for i, n in enumerate(names) if n in names[:i]), None)
        if twice is not None:
            raise f(f"script {twice!r} is named twice")
        return tuple(names)

    def rooms(self) -> dict[str, Room]:
        out = {}
        for name, spec in self.table("rooms").items():
            spec = self.fields("rooms", name, spec, {"rect"}, {"rect"})
            f = lambda m, n=name: self.fail("rooms", n, f"{n}: {m}")  # noqa: E731
            if self.vocab.kind(name) != "room":
                raise f("not a room of the vocabulary")
            x0, y0, x1, y1 = _vec(spec["rect"], 4, "rect", f)
            if x1 <= x0 or y1 <= y0:
                raise f("rect must be [x_min, y_min, x_max, y_max] with min < max")
            out[name] = Room(name, (x0, y0, x1, y1))
        for e in self.vocab.of_kind("room"):
            if e.name not in out:
                raise self.fail("rooms", None, f"room {e.name!r} of the vocabulary has no rect")
        return out

    def walls(self, size: tuple[float, ...]) -> tuple[Wall, ...]:
        walls = self.data.get("walls")
        if not isinstance(walls, list) or not walls:
            raise self.fail(None, None, "missing [[walls]]")
        heads = [i for i, line in enumerate(self.lines, 1) if line.strip() == "[[walls]]"]
        out = []
        for i, spec in enumerate(walls):
            line = heads[i] if i < len(heads) else None
            f = lambda m, n=i + 1, line=line: VirbotError(f"wall {n}: {m}", self.where, line)  # noqa: E731
            if not isinstance(spec, dict) or set(spec) - {"from", "to", "gaps"}:
                raise f("a wall has from, to and optional gaps")
            a, b = _vec(spec.get("from"), 2, "from", f), _vec(spec.get("to"), 2, "to", f)
            if (a[0] != b[0]) == (a[1] != b[1]):
                raise f("walls must be axis-aligned and have a length")
            axis = 0 if a[1] == b[1] else 1
            lo, hi = sorted((a[axis], b[axis]))
            gaps = []
            for g in spec.get("gaps", []):
                g0, g1 = _vec(g, 2, "a gap", f)
                if not lo <= g0 < g1 <= hi:
                    raise f(f"gap {[g0, g1]} must lie within the wall ({lo}..{hi})")
                gaps.append((g0, g1))
            out.append(Wall(a, b, tuple(gaps)))  # type: ignore[arg-type]
        return tuple(out)

    def kinds(self) -> dict[str, Kind]:
        out = {}
        allowed = {"shape", "size", "colour", "mass", "pours", "parts", "wall", "shelves", "door", "aim",
                   "top", "leg", "seat_height", "back", "arm"}
        for name, spec in self.table("kinds").items():
            spec = self.fields(f"kinds.{name}", "shape", spec, allowed, {"shape", "size"}) if isinstance(spec, dict) \
                else self.fields("kinds", name, spec, allowed, set())
            f = lambda m, n=name: self.fail(f"kinds.{n}", None, f"kind {n}: {m}")  # noqa: E731
            shape = spec["shape"]
            if shape not in SHAPES:
                raise f(f"unknown shape {shape!r} (shapes: {', '.join(SHAPES)})")
            size = _vec(spec["size"], 3, "size", f, 0.001)
            colour = self.colour(spec.get("colour", [0.7, 0.7, 0.7]), f)
            mass = _num(spec, "mass", 0.0, f)
            if mass < 0:
                raise f("mass must be positive")
            shelves: tuple[float, ...] = ()
            if shape == "parts":
                raw = spec.get("parts")
                if not isinstance(raw, list) or not raw:
                    raise f("a 'parts' shape needs a list of parts")
                parts = tuple(self.part(p, colour, f) for p in raw)
            else:
                parts, shelves = _shape_parts(shape, size, colour, spec, f)  # type: ignore[arg-type]
            if mass > 0:
                if shape not in ("box", "cylinder"):
                    raise f("objects (kinds with a mass) are boxes or cylinders")
                parts = (Part(shape, (0.0, 0.0, 0.0), size, colour),)  # type: ignore[arg-type]
            door = None
            if "door" in spec:
                if shape != "cabinet":
                    raise f("only a cabinet has a door")
                door = self.door(spec["door"], f)
            aim = spec.get("aim", "centre")
            if aim not in ("top", "centre"):
                raise f("aim is top or centre")
            out[name] = Kind(name, shape, size, colour, mass, bool(spec.get("pours", False)),  # type: ignore[arg-type]
                             parts, shelves, door, aim)
        return out

    def part(self, p: Any, colour: Colour, f: Any) -> Part:
        if (not isinstance(p, dict) or len({"box", "cylinder"} & set(p)) != 1
                or set(p) - {"box", "cylinder", "size", "colour"}):
            raise f("a part is { box = [x, y, z], size = [sx, sy, sz], colour = [r, g, b] } (or cylinder = ...)")
        shape = "box" if "box" in p else "cylinder"
        return Part(shape, _vec(p[shape], 3, shape, f), _vec(p.get("size"), 3, "size", f, 0.001),  # type: ignore[arg-type]
                    self.colour(p.get("colour", list(colour)), f))

    def door(self, spec: Any, f: Any) -> DoorSpec:
        keys = {"hinge", "thickness", "max_angle", "handle_height", "handle_length", "handle_colour"}
        if not isinstance(spec, dict) or set(spec) - keys:
            raise f(f"door fields: {', '.join(sorted(keys))}")
        if spec.get("hinge") not in ("left", "right"):
            raise f("door hinge must be left or right")
        max_angle = _num(spec, "max_angle", 90.0, f)
        if not 10 <= max_angle <= 180:
            raise f("door max_angle goes from 10 to 180 degrees")
        return DoorSpec(spec["hinge"], _num(spec, "thickness", 0.03, f), math.radians(max_angle),
                        _num(spec, "handle_height", 1.0, f), _num(spec, "handle_length", 0.3, f),
                        self.colour(spec.get("handle_colour", [0.3, 0.3, 0.3]), f))

    def placed(self, section: str, kinds: dict[str, Kind], rooms: dict[str, Room],
               furniture: dict[str, Placed]) -> dict[str, Placed]:
        is_obj = section == "objects"
        vkind = "object" if is_obj else "furniture"
        out: dict[str, Placed] = {}
        allowed = {"kind", "at", "yaw", *(("on", "in", "shelf") if is_obj else ("room",))}
        for name, spec in self.table(section).items():
            spec = self.fields(section, name, spec, allowed, {"kind", "at"} | (set() if is_obj else {"room"}))
            f = lambda m, n=name: self.fail(section, n, f"{n}: {m}")  # noqa: E731
            if self.vocab.kind(name) != vkind:
                raise f(f"not {'an object' if is_obj else 'a furniture item'} of the vocabulary")
            kind = kinds.get(spec["kind"])
            if kind is None:
                raise f(f"unknown kind {spec['kind']!r}")
            if (kind.mass > 0) != is_obj:
                raise f(f"kind {kind.name} is {'furniture (no mass)' if is_obj else 'an object (it has a mass)'}")
            at = spec["at"]
            yaw = math.radians(_num(spec, "yaw", 0.0, f))
            if not is_obj:
                x, y = _vec(at, 2, "at", f)
                room = spec["room"]
                if room not in rooms:
                    raise f(f"unknown room {room!r}")
                if not rooms[room].holds(x, y):
                    raise f(f"at {[x, y]} is not inside the {room}")
                out[name] = Placed(name, kind, room, Pose.of((x, y, 0.0), yaw_quat(yaw)), "", False)
                continue
            if ("on" in spec) == ("in" in spec):
                raise f("say what the object is on or in (one of on = ..., in = ...)")
            support = spec["on"] if "on" in spec else spec["in"]
            inside = "in" in spec
            holder = furniture.get(support)
            if holder is None:
                raise f(f"unknown furniture {support!r}")
            x, y, z = _resting_point(at, spec, holder, support, inside, f)
            pose = Pose.of((x, y, z + kind.size[2] / 2), yaw_quat(yaw))
            box = world_box(holder.pose, holder.kind.parts)
            if not box.holds_xy(pose.p):
                raise f(f"at {[x, y]} is not over the {support}")
            out[name] = Placed(name, kind, holder.room, pose, support, inside)
        if is_obj:
            self.covered("objects", "object", out)
        return out

    def covered(self, section: str, vkind: str, placed: Mapping[str, object]) -> None:
        """Every entry of the vocabulary of ``vkind`` is placed (furniture: or is a mark;
        an object class, "the drinks", is no one thing and is not placed)."""
        for e in self.vocab.of_kind(vkind):
            if e.name not in placed and OBJECT_CLASS not in e.categories:
                mark = " (or a mark: a place node with mark = true)" if vkind == "furniture" else ""
                raise self.fail(section, None, f"{vkind} {e.name!r} of the vocabulary is not placed in "
                                f"[{section}]{mark}")

    def places(self, rooms: dict[str, Room], furniture: dict[str, Placed]
               ) -> tuple[dict[str, Place], tuple[tuple[str, str, float], ...]]:
        table = self.table("places")
        radius = _num(table, "default_radius", 0.35, lambda m: self.fail("places", "default_radius", m))
        nodes = self.table("nodes", table)
        out: dict[str, Place] = {}
        marks = {n for n, spec in nodes.items() if isinstance(spec, dict) and spec.get("mark") is True}
        self.covered("furniture", "furniture", {**furniture, **dict.fromkeys(marks)})
        for name, spec in nodes.items():
            spec = self.fields("places.nodes", name, spec, {"at", "room", "stop", "door", "radius", "mark"}, {"at"})
            f = lambda m, n=name: self.fail("places.nodes", n, f"place {n}: {m}")  # noqa: E731
            mark = spec.get("mark", False)
            if not isinstance(mark, bool):
                raise f("mark is true or false")
            if mark and (self.vocab.kind(name) != "furniture" or name in furniture):
                raise f("a mark is a furniture item of the vocabulary with no body (not placed in [furniture])")
            if mark and ("stop" in spec or spec.get("door") or "room" not in spec):
                raise f("a mark names its room and is no stop and no door")
            x, y = _vec(spec["at"], 2, "at", f)
            room = spec.get("room") or (rooms_at := [r.name for r in rooms.values() if r.holds(x, y)]) and rooms_at[0]
            stop = spec.get("stop", "")
            if stop and stop not in furniture:
                raise f(f"stop names unknown furniture {stop!r}")
            if stop and furniture[stop].room != room and not spec.get("room"):
                raise f(f"the stop of the {stop} lies outside the {furniture[stop].room}")
            if "room" in spec and spec["room"] not in rooms:
                raise f(f"unknown room {spec['room']!r}")
            if mark and not rooms[spec["room"]].holds(x, y):
                raise f(f"at {[x, y]} is not inside the {spec['room']}")
            out[name] = Place(name, (x, y), room or "", stop, bool(spec.get("door", False)),
                              _num(spec, "radius", radius, f), mark)
        for r in rooms:
            if not any(p.room == r and not p.stop and not p.door and not p.mark for p in out.values()):
                raise self.fail("places.nodes", None, f"room {r!r} has no place node")
        for n in furniture:
            if not any(p.stop == n for p in out.values()):
                raise self.fail("places.nodes", None, f"furniture {n!r} has no stop (a place with stop = {n!r})")
        raw = table.get("edges")
        if not isinstance(raw, list):
            raise self.fail("places", "edges", "edges must be a list of [a, b] or [a, b, length]")
        edges = []
        for e in raw:
            f = lambda m, e=e: self.fail("places", "edges", f"edge {e}: {m}")  # noqa: E731
            if not isinstance(e, list) or len(e) not in (2, 3) or not all(isinstance(n, str) for n in e[:2]):
                raise f("expected [a, b] or [a, b, length]")
            for n in e[:2]:
                if n not in out:
                    raise f(f"unknown place {n!r}")
            length = math.dist(out[e[0]].xy, out[e[1]].xy) if len(e) == 2 else e[2]
            if not isinstance(length, (int, float)) or length <= 0:
                raise f("length must be a positive number")
            edges.append((e[0], e[1], round(float(length), 4)))
        g = nx.Graph([(a, b) for a, b, _ in edges])
        g.add_nodes_from(out)
        if not nx.is_connected(g):
            parts = sorted(sorted(c)[0] for c in nx.connected_components(g))
            raise self.fail("places", "edges", f"the place graph is not connected (parts hold {', '.join(parts)})")
        return out, tuple(edges)

    def cameras(self) -> dict[str, Camera]:
        out = {}
        for name, spec in self.table("cameras").items():
            spec = self.fields("cameras", name, spec, {"position", "look_at", "up", "fov", "mount"},
                               {"position", "look_at"})
            f = lambda m, n=name: self.fail("cameras", n, f"camera {n}: {m}")  # noqa: E731
            mount = spec.get("mount", "")
            if mount not in ("", "robot", "head"):
                raise f("mount is robot or head")
            fov = _num(spec, "fov", 60.0, f)
            if not 5 <= fov <= 150:
                raise f("fov goes from 5 to 150 degrees")
            pos, at = _vec(spec["position"], 3, "position", f), _vec(spec["look_at"], 3, "look_at", f)
            if math.dist(pos, at) < 1e-6:
                raise f("look_at must differ from position")
            out[name] = Camera(name, pos, at, _vec(spec.get("up", [0, 0, 1]), 3, "up", f),  # type: ignore[arg-type]
                               math.radians(fov), mount)
        return out

    def people(self) -> dict[str, Person]:
        out = {}
        for name, spec in self.table("people").items():
            spec = self.fields("people", name, spec, {"eye_height", "speed", "colour", "garment", "asks"},
                               {"eye_height"})
            f = lambda m, n=name: self.fail("people", n, f"{n}: {m}")  # noqa: E731
            if self.vocab.kind(name) != "person" and name != USER:
                raise f(f"not a person of the vocabulary (nor {USER!r}, who speaks to the robot)")
            clothing = None
            colour = spec.get("colour", [0.5, 0.5, 0.5])
            if isinstance(colour, str) or "garment" in spec:
                if not isinstance(colour, str) or "garment" not in spec:
                    raise f("clothing is a colour and a garment, both words of docs/gpsr.md "
                            "(colour = \"red\", garment = \"coat\")")
                clothing = Clothing(_atom(colour, "colour", f), _atom(spec["garment"], "garment", f))
                rgb = COLOUR_RGB[clothing.colour]
            else:
                rgb = self.colour(colour, f)
            asks = spec.get("asks", "")
            if not isinstance(asks, str):
                raise f("asks: the question they ask, in words")
            out[name] = Person(name, _num(spec, "eye_height", None, f, True), _num(spec, "speed", 1.0, f, True),
                               rgb, clothing, asks)
        return out

    def avatar(self) -> Avatar:
        a = self.table("avatar")
        f = lambda m: self.fail("avatar", None, f"avatar: {m}")  # noqa: E731
        return Avatar(_num(a, "head_radius", 0.1, f), _vec(a.get("hand_size"), 3, "hand_size", f, 0.001),  # type: ignore[arg-type]
                      self.colour(a.get("skin_colour", [0.9, 0.75, 0.6]), f),
                      _num(a, "grab_radius", 0.15, f), _num(a, "grip_closed", 0.5, f),
                      _num(a, "seated_drop", 0.6, f), _vec(a.get("body_size", [0.32, 0.84]), 2, "body_size", f, 0.01),  # type: ignore[arg-type]
                      self.colour(a.get("body_colour", [0.5, 0.5, 0.55]), f),
                      self.colour(a.get("glasses_colour", [0.1, 0.1, 0.1]), f))

    def lights(self) -> Lights:
        spec = self.table("lights")
        f = lambda m: self.fail("lights", None, f"lights: {m}")  # noqa: E731
        sun = spec.get("sun", {})
        if not isinstance(sun, dict) or set(sun) - {"direction", "colour", "shadow", "shadow_map"}:
            raise f("sun = { direction = [x, y, z], colour = [r, g, b], shadow = true, shadow_map = 1024 }")
        lamps = spec.get("lamps", [])
        if not isinstance(lamps, list) or not all(isinstance(x, dict) and set(x) == {"position", "colour"}
                                                  for x in lamps):
            raise f("lamps = [{ position = [x, y, z], colour = [r, g, b] }, ...]")
        shadow_map = sun.get("shadow_map", 1024)
        if not isinstance(shadow_map, int) or not 64 <= shadow_map <= 8192:
            raise f("shadow_map is a whole number of pixels from 64 to 8192")
        return Lights(_vec(spec.get("ambient", [0.4, 0.4, 0.4]), 3, "ambient", f, 0.0),  # type: ignore[arg-type]
                      _vec(sun.get("direction", [0.3, 0.5, -1.0]), 3, "sun direction", f),  # type: ignore[arg-type]
                      _vec(sun.get("colour", [0.9, 0.9, 0.9]), 3, "sun colour", f, 0.0),  # type: ignore[arg-type]
                      bool(sun.get("shadow", True)), shadow_map,
                      tuple((_vec3(x["position"], "lamp position", f), _vec3(x["colour"], "lamp colour", f, 0.0))
                            for x in lamps))

    def physics(self) -> PhysicsParams:
        spec = self.table("physics")
        names = list(PhysicsParams.__dataclass_fields__)
        extra = sorted(set(spec) - set(names))
        if extra:
            raise self.fail("physics", extra[0], f"physics: unknown setting {extra[0]!r}")
        values = {}
        for n in names:
            f = lambda m, n=n: self.fail("physics", n, f"physics {n}: {m}")  # noqa: E731
            values[n] = _num(spec, n, None, f)
            if values[n] < 0:
                raise f("must not be negative")
        return PhysicsParams(**values)

    def perception(self) -> PerceptionParams:
        spec = self.table("perception")
        names = list(PerceptionParams.__dataclass_fields__)
        extra = sorted(set(spec) - set(names))
        if extra:
            raise self.fail("perception", extra[0], f"perception: unknown setting {extra[0]!r}")
        angles = {"point_max_down", "point_finger", "point_cone", "point_sigma", "gaze_cone", "door_moved", "pour_tilt"}
        values = {}
        for n in names:
            f = lambda m, n=n: self.fail("perception", n, f"perception {n}: {m}")  # noqa: E731
            if n not in spec:
                raise self.fail("perception", None, f"perception: missing setting {n!r}")
            v = _num(spec, n, None, f)
            if v < 0:
                raise f("must not be negative")
            values[n] = math.radians(v) if n in angles else v
        return PerceptionParams(**values)

    def robot(self) -> RobotSpec:
        r = self.table("robot")
        f = lambda m: self.fail("robot", None, f"robot: {m}")  # noqa: E731
        parts = r.get("parts")
        if not isinstance(parts, list) or not parts:
            raise f("the robot needs parts")
        faces = r.get("faces", {})
        if not isinstance(faces, dict) or not all(isinstance(v, list) and v for v in faces.values()):
            raise f("faces: each expression needs a list of parts")
        team = r.get("team", {})
        if not (isinstance(team, dict) and set(team) <= {"name", "country", "affiliation"}
                and all(isinstance(v, str) and v.strip() for v in team.values())):
            raise f("team: name, country and affiliation, each in words")
        return RobotSpec(tuple(self.part(p, (0.5, 0.5, 0.5), f) for p in parts),
                         _vec(r.get("hand"), 3, "hand", f), _vec(r.get("hand_size"), 3, "hand_size", f, 0.001),  # type: ignore[arg-type]
                         self.colour(r.get("hand_colour", [0.2, 0.2, 0.2]), f),
                         MappingProxyType({e: tuple(self.part(p, (0.1, 0.1, 0.1), f) for p in ps)
                                           for e, ps in faces.items()}), MappingProxyType(dict(team)))

    def start(self, places: dict[str, Place], people: dict[str, Person]) -> dict[str, Start]:
        out = {}
        for name, spec in self.table("start").items():
            spec = self.fields("start", name, spec, {"at", "seated", "yaw", "pose", "gesture"}, {"at"})
            f = lambda m, n=name: self.fail("start", n, f"{n}: {m}")  # noqa: E731
            if name != "robot" and name not in people:
                raise f("the start names the robot or a person of [people]")
            if spec["at"] not in places:
                raise f(f"unknown place {spec['at']!r}")
            pose = _atom(spec["pose"], "pose", f) if "pose" in spec else ""
            gesture = _atom(spec["gesture"], "gesture", f) if "gesture" in spec else ""
            if (pose or gesture) and (name == "robot" or people[name].clothing is None):
                raise f("a pose or gesture is a person's with clothing ([people] colour and garment)")
            seated = bool(spec.get("seated", pose == "sitting"))
            if pose and seated != (pose == "sitting"):
                raise f(f"seated = {str(seated).lower()} says otherwise than pose = {pose!r}")
            out[name] = Start(name, spec["at"], seated, math.radians(_num(spec, "yaw", 0.0, f)), pose, gesture)
        if "robot" not in out:
            raise self.fail("start", None, "the start must place the robot")
        return out


def _atom(value: Any, what: str, f: Any) -> str:
    """A pose, gesture, colour or garment: one of the lexicon's [describe] atoms (docs/gpsr.md)."""
    known = atoms()[what]
    if not isinstance(value, str) or value not in known:
        raise f(f"unknown {what} {value!r} ({what}s: {', '.join(known)})")
    return value


def _resting_point(at: Any, spec: dict[str, Any], holder: Placed, support: str, inside: bool,
                   f: Any) -> tuple[float, float, float]:
    """Where an object's base is: ``at`` in full, or its x, y on the holder's shelf or top."""
    if not isinstance(at, list) or len(at) not in (2, 3):
        raise f("at must be [x, y] on its holder or [x, y, z] in the room")
    if len(at) == 3:
        x, y, z = _vec(at, 3, "at", f)
        return x, y, z
    x, y = _vec(at, 2, "at", f)
    if inside:
        shelves = holder.kind.shelves
        shelf = spec.get("shelf", 0)
        if not shelves:
            raise f(f"{support} has no shelves to put things in (use on = {support!r})")
        if isinstance(shelf, bool) or not isinstance(shelf, int) or not 0 <= shelf < len(shelves):
            raise f(f"shelf must be a whole number from 0 to {len(shelves) - 1} ({support} has "
                    f"{len(shelves)})")
        return x, y, shelves[shelf]
    top = top_under(holder, (x, y))
    if top is None:
        raise f(f"at {[x, y]} is not over the {support}")
    return x, y, top
