"""An arena's layout hint, read and checked against the arena's word lists.

A layout hint (``maps/layout.toml`` of an arena folder, or a file given with ``--layout``;
docs/arenas.md) is written by hand from the arena's map picture: the house size, each room
as a rectangle, the doors (between two rooms, or a room and "outside": where on the wall and
how wide) and, for every location of the published list, its room, where it stands, its
footprint, height, kind (table, counter, cabinet, shelf, seat, sofa, bed, appliance, bin,
lamp, plant, or mark: a place with no body) and the side a person uses it from.
:func:`read_layout` reads it, every mistake at the hint's line; :mod:`.arena_scene` lays the
scene out from it.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..core.arena import FILES, PLACEMENT, Arena, Word, atom
from ..core.errors import VirbotError
from ..core.files import display, finite_number, line_of, load_toml
from .loader import house_size

LAYOUT = "maps/layout.toml"
"""Where an arena folder keeps its layout hint."""
KINDS = ("table", "counter", "cabinet", "shelf", "seat", "sofa", "bed", "appliance", "bin", "lamp",
         "plant", "mark")
"""What a location may be; a mark (an entrance, an exit) is a place with no body."""
FACING = {"south": 0.0, "north": 180.0, "east": 90.0, "west": -90.0}
"""The yaw (degrees, as scene.toml has it) that turns a kind's front, local -y, to a side."""
OUTSIDE = "outside"
WALL_SLACK = 0.05
"""How far (m) a footprint may reach past its room's edge: into the wall, half its thickness."""
STOP_GAP = 0.45
"""How far (m) in front of a location its stop is: where the robot's base, 0.5 m across,
stands to use it with room to spare."""
STOP_CLEAR = 0.1
"""How near (m) a stop may come to another location's footprint or a wall."""

@dataclass(frozen=True)
class RoomHint:
    name: str
    """The room's atom (as the vocabulary names it)."""
    rect: tuple[float, float, float, float]
    """x_min, y_min, x_max, y_max, metres."""
    line: int | None


@dataclass(frozen=True)
class DoorHint:
    rooms: tuple[str, str]
    """The two rooms' atoms, or one and :data:`OUTSIDE`."""
    at: tuple[float, float]
    """The middle of the opening, on the wall (metres)."""
    width: float
    line: int | None

    @property
    def name(self) -> str:
        return f"door-{self.rooms[0]}-{self.rooms[1]}"


@dataclass(frozen=True)
class LocationHint:
    name: str
    room: str
    at: tuple[float, float]
    """The footprint's centre, metres."""
    size: tuple[float, float]
    """Width along the side faced, depth (m)."""
    height: float
    kind: str
    facing: str
    placement: bool
    line: int | None

    @property
    def yaw(self) -> float:
        """Degrees, as scene.toml turns a kind (its front, local -y, to the side faced)."""
        return FACING[self.facing]

    def world(self, x: float, y: float) -> tuple[float, float]:
        """A point of the kind's frame in the world."""
        c, s = math.cos(math.radians(self.yaw)), math.sin(math.radians(self.yaw))
        return self.at[0] + c * x - s * y, self.at[1] + s * x + c * y

    @property
    def footprint(self) -> tuple[float, float, float, float]:
        """The world rectangle it stands on (x_min, y_min, x_max, y_max)."""
        w, d = self.size if self.facing in ("south", "north") else self.size[::-1]
        return self.at[0] - w / 2, self.at[1] - d / 2, self.at[0] + w / 2, self.at[1] + d / 2

    @property
    def stop(self) -> tuple[float, float]:
        """Where one stands to use it: :data:`STOP_GAP` in front of its front."""
        return self.world(0.0, -self.size[1] / 2 - STOP_GAP)


@dataclass(frozen=True)
class Layout:
    source: str
    """The hint file, as errors name it."""
    size: tuple[float, float]
    rooms: tuple[RoomHint, ...]
    doors: tuple[DoorHint, ...]
    locations: tuple[LocationHint, ...]


# ------------------------------------------------------------------------------ reading

def read_layout(path: Path, arena: Arena) -> Layout:
    """Read a layout hint and check it against the arena's word lists: a room or location
    missing or spelled otherwise, an unknown kind, rooms that overlap or leave floor
    uncovered, a door not on a wall its rooms share, a location outside its room: each an
    error at the hint's line."""
    return _Reader(path, arena).layout()


class _Reader:
    def __init__(self, path: Path, arena: Arena) -> None:
        self.data, self.lines = load_toml(path)
        self.where = display(path)
        self.arena = arena

    def fail(self, msg: str, key: str | None = None, section: str | None = None,
             line: int | None = None) -> VirbotError:
        if line is None and (key or section):
            line = line_of(self.lines, key, section) if key else line_of(self.lines, section or "")
        return VirbotError(msg, self.where, line)

    def listed(self, what: str) -> str:
        return display(self.arena.folder / FILES[what])

    def layout(self) -> Layout:
        extra = sorted(set(self.data) - {"size", "rooms", "doors", "locations"})
        if extra:
            raise self.fail(f"unknown table or key {extra[0]!r} (a layout has size, [rooms], [[doors]], "
                            "[locations]; docs/arenas.md)", extra[0])
        size = house_size(self.data, lambda m: self.fail(m, "size"))
        rooms = self.rooms(size)
        doors = self.doors(rooms, size)
        locations = self.locations(rooms)
        self.connected(rooms, doors)
        return Layout(self.where, size, tuple(rooms.values()), doors, locations)

    def table(self, key: str) -> dict[str, Any]:
        v = self.data.get(key)
        if not isinstance(v, dict) or not v:
            raise self.fail(f"missing table [{key}]", key if key in self.data else None)
        return v

    def names(self, section: str, table: dict[str, Any], words: Sequence[Word], what: str, file: str) -> dict[str, str]:
        """Hint key -> atom, each a word of the list; every word of the list in the hint."""
        known = {w.name: w for w in words}
        out: dict[str, str] = {}
        for key in table:
            name = atom(key)
            if name not in known:
                near = difflib.get_close_matches(name, list(known), 1, 0.6)
                hint = f"; did you mean {near[0].replace('-', ' ')!r}?" if near else ""
                raise self.fail(f"{key!r} is not one of the {what} of {self.listed(file)}{hint}", key, section)
            if name in out.values():
                raise self.fail(f"{key!r}: the {what[:-1]} {name!r} is given twice", key, section)
            out[key] = name
        for w in words:
            if w.name not in out.values():
                raise self.fail(f"{what[:-1]} {w.said[0]!r} ({self.listed(file)}:{w.line}) is missing from "
                                f"[{section}]", section=section)
        return out

    def rooms(self, size: tuple[float, float]) -> dict[str, RoomHint]:
        table = self.table("rooms")
        out: dict[str, RoomHint] = {}
        for key, name in self.names("rooms", table, self.arena.rooms, "rooms", "rooms").items():
            line = line_of(self.lines, key, "rooms")
            f = lambda m, key=key, line=line: self.fail(f"room {key!r}: {m}", line=line)  # noqa: E731
            x0, y0, x1, y1 = _numbers(table[key], 4, "rect [x_min, y_min, x_max, y_max]", f)
            if x1 <= x0 or y1 <= y0:
                raise f("rect must be [x_min, y_min, x_max, y_max] with min < max")
            if x0 < 0 or y0 < 0 or x1 > size[0] or y1 > size[1]:
                raise f(f"rect {[x0, y0, x1, y1]} reaches outside the house (size {list(size)})")
            for other in out.values():
                ox0, oy0, ox1, oy1 = other.rect
                if min(x1, ox1) - max(x0, ox0) > 1e-6 and min(y1, oy1) - max(y0, oy0) > 1e-6:
                    raise f(f"overlaps the {other.name} (rooms share walls, not floor)")
            out[name] = RoomHint(name, (x0, y0, x1, y1), line)
        gap = _uncovered([r.rect for r in out.values()], size)
        if gap is not None:
            raise self.fail(f"the rooms leave the floor at {[round(v, 3) for v in gap]} in no room (every point "
                            "of the house is in one room)", section="rooms")
        return out

    def doors(self, rooms: Mapping[str, RoomHint], size: tuple[float, float]) -> tuple[DoorHint, ...]:
        raw = self.data.get("doors", [])
        if not isinstance(raw, list):
            raise self.fail("doors are [[doors]] tables", "doors")
        heads = [i for i, text in enumerate(self.lines, 1) if text.strip().startswith("[[doors]]")]
        said = {atom(k): k for k in self.data.get("rooms", {})}
        out = []
        for i, spec in enumerate(raw):
            line = heads[i] if i < len(heads) else None
            f = lambda m, n=i + 1, line=line: self.fail(f"door {n}: {m}", line=line)  # noqa: E731
            if not isinstance(spec, dict) or set(spec) != {"between", "at", "width"}:
                raise f("a door has between = [room, room or \"outside\"], at = [x, y] and width")
            between = spec["between"]
            if not isinstance(between, list) or len(between) != 2 or not all(isinstance(b, str) for b in between):
                raise f("between names two rooms, or a room and \"outside\"")
            pair = tuple(OUTSIDE if b == OUTSIDE else atom(b) for b in between)
            for b, n in zip(between, pair):
                if n != OUTSIDE and n not in rooms:
                    raise f(f"{b!r} is not a room of [rooms]")
            if pair[0] == pair[1]:
                raise f("a door joins two different rooms (or a room and \"outside\")")
            x, y = _numbers(spec["at"], 2, "at [x, y]", f)
            at = (x, y)
            width = spec["width"]
            if not finite_number(width) or width <= 0:
                raise f("width must be a positive number (metres)")
            names = " and ".join(said.get(n, n) for n in pair)
            rects = [rooms[n].rect if n != OUTSIDE else None for n in pair]
            walls = shared_walls(rects[0], rects[1], size)
            if not walls:
                raise f(f"the {names} share no wall")
            if not any(on_wall(at, float(width), w) for w in walls):
                shared = "; ".join(_describe(w) for w in walls)
                raise f(f"at {list(at)} ({float(width):g} m wide) is not on a wall the {names} share ({shared})")
            out.append(DoorHint((pair[0], pair[1]), at, float(width), line))
        return tuple(out)

    def locations(self, rooms: Mapping[str, RoomHint]) -> tuple[LocationHint, ...]:
        table = self.table("locations")
        words = {w.name: w for w in self.arena.locations}
        fields = {"room", "at", "size", "height", "kind", "facing"}
        out: list[LocationHint] = []
        for key, name in self.names("locations", table, self.arena.locations, "locations", "locations").items():
            line = line_of(self.lines, key, "locations")
            f = lambda m, key=key, line=line: self.fail(f"{key!r}: {m}", line=line)  # noqa: E731
            spec = table[key]
            if not isinstance(spec, dict):
                raise f("expected { room, at, size, height, kind, facing }")
            if set(spec) - fields:
                raise f(f"unknown field {sorted(set(spec) - fields)[0]!r} (fields: {', '.join(sorted(fields))})")
            if fields - set(spec):
                raise f(f"missing field {sorted(fields - set(spec))[0]!r}")
            room = atom(spec["room"]) if isinstance(spec["room"], str) else ""
            if room not in rooms:
                raise f(f"room {spec['room']!r} is not a room of [rooms]")
            kind = spec["kind"]
            if kind not in KINDS:
                raise f(f"unknown kind {kind!r} (kinds: {', '.join(KINDS)})")
            if spec["facing"] not in FACING:
                raise f(f"facing {spec['facing']!r} is north, south, east or west (the side one uses it from)")
            at = _numbers(spec["at"], 2, "at [x, y]", f)
            size = _numbers(spec["size"], 2, "size [width, depth]", f)
            height = spec["height"]
            if min(size) <= 0 or not finite_number(height) or height < 0 or (kind != "mark" and height <= 0):
                raise f("size and height must be positive (metres; a mark's height may be 0)")
            placement = PLACEMENT in words[name].categories
            if placement and kind in ("mark", "lamp"):
                raise f(f"a placement ((p) in {self.listed('locations')}:{words[name].line}) needs a top to put "
                        f"things on, and a {kind} has none")
            loc = LocationHint(name, room, at, size, float(height), kind, spec["facing"], placement, line)  # type: ignore[arg-type]
            x0, y0, x1, y1 = rooms[room].rect
            fx0, fy0, fx1, fy1 = loc.footprint
            if not (x0 <= at[0] < x1 and y0 <= at[1] < y1) or fx0 < x0 - WALL_SLACK or fy0 < y0 - WALL_SLACK \
                    or fx1 > x1 + WALL_SLACK or fy1 > y1 + WALL_SLACK:
                raise f(f"its footprint [{fx0:.2f}, {fy0:.2f}, {fx1:.2f}, {fy1:.2f}] is not inside the "
                        f"{spec['room']} {list(rooms[room].rect)}")
            out.append(loc)
        for loc in out:
            self.stop_is_free(loc, out, rooms[loc.room])
        return tuple(out)

    def stop_is_free(self, loc: LocationHint, all_: Sequence[LocationHint], room: RoomHint) -> None:
        """A location is used from its front: that floor must be in its room and free."""
        if loc.kind == "mark":
            return
        x, y = loc.stop
        x0, y0, x1, y1 = room.rect
        where = f"the floor {STOP_GAP:g} m in front of it, [{x:.2f}, {y:.2f}], where the robot stands to use it,"
        if not (x0 + STOP_CLEAR <= x <= x1 - STOP_CLEAR and y0 + STOP_CLEAR <= y <= y1 - STOP_CLEAR):
            raise self.fail(f"{where} is not in the {loc.room} (turn it: facing names the side it is used "
                            "from)", line=loc.line)
        for other in all_:
            if other is not loc and other.kind != "mark":
                ox0, oy0, ox1, oy1 = other.footprint
                if ox0 - STOP_CLEAR < x < ox1 + STOP_CLEAR and oy0 - STOP_CLEAR < y < oy1 + STOP_CLEAR:
                    raise self.fail(f"{where} is taken by the {other.name}", line=loc.line)

    def connected(self, rooms: Mapping[str, RoomHint], doors: Sequence[DoorHint]) -> None:
        first = next(iter(rooms))
        reached, todo = {first}, [first]
        while todo:
            r = todo.pop()
            for d in doors:
                if r in d.rooms:
                    other = d.rooms[1] if d.rooms[0] == r else d.rooms[0]
                    if other != OUTSIDE and other not in reached:
                        reached.add(other)
                        todo.append(other)
        for room in rooms.values():
            if room.name not in reached:
                raise self.fail(f"no door leads from the {first} to the {room.name} (add a [[doors]] between "
                                "them)", line=room.line)


def _numbers(v: Any, n: int, what: str, fail: Callable[[str], VirbotError]) -> tuple[float, ...]:
    if not isinstance(v, list) or len(v) != n or not all(finite_number(x) for x in v):
        raise fail(f"{what} must be a list of {n} numbers")
    return tuple(float(x) for x in v)


def _uncovered(rects: Sequence[tuple[float, float, float, float]], size: tuple[float, float]
               ) -> tuple[float, float] | None:
    """A floor point in no rectangle (the middle of the first such cell between their edges)."""
    xs = sorted({0.0, size[0], *(r[0] for r in rects), *(r[2] for r in rects)})
    ys = sorted({0.0, size[1], *(r[1] for r in rects), *(r[3] for r in rects)})
    for a, b in zip(ys, ys[1:]):
        for c, d in zip(xs, xs[1:]):
            x, y = (c + d) / 2, (a + b) / 2
            if b - a > 1e-6 and d - c > 1e-6 and not any(r[0] <= x <= r[2] and r[1] <= y <= r[3] for r in rects):
                return x, y
    return None


Segment = tuple[int, float, float, float]
"""A wall segment: axis (0: along x, at y = c; 1: along y, at x = c), c, from, to."""


def shared_walls(a: tuple[float, float, float, float] | None, b: tuple[float, float, float, float] | None,
                  size: tuple[float, float]) -> list[Segment]:
    """Where two rooms' rectangles touch (None: the outside, beyond the house's walls)."""
    if a is None:
        a, b = b, a
    assert a is not None
    x0, y0, x1, y1 = a
    if b is None:
        w, d = size
        edges: list[tuple[bool, Segment]] = [(y0 == 0, (0, 0.0, x0, x1)), (y1 == d, (0, d, x0, x1)),
                                              (x0 == 0, (1, 0.0, y0, y1)), (x1 == w, (1, w, y0, y1))]
        return [seg for on_edge, seg in edges if on_edge]
    bx0, by0, bx1, by1 = b
    out: list[Segment] = []
    for c in {y for y in (y0, y1) if y in (by0, by1) and (y == y0) != (y == by0)}:
        if min(x1, bx1) - max(x0, bx0) > 1e-6:
            out.append((0, c, max(x0, bx0), min(x1, bx1)))
    for c in {x for x in (x0, x1) if x in (bx0, bx1) and (x == x0) != (x == bx0)}:
        if min(y1, by1) - max(y0, by0) > 1e-6:
            out.append((1, c, max(y0, by0), min(y1, by1)))
    return out


def on_wall(at: tuple[float, float], width: float, wall: Segment) -> bool:
    axis, c, s, e = wall
    along, across = (at[0], at[1]) if axis == 0 else (at[1], at[0])
    return abs(across - c) < 1e-6 and along - width / 2 >= s - 1e-6 and along + width / 2 <= e + 1e-6


def _describe(wall: Segment) -> str:
    axis, c, s, e = wall
    return f"y = {c:g} from x = {s:g} to {e:g}" if axis == 0 else f"x = {c:g} from y = {s:g} to {e:g}"
