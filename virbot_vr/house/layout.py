"""An arena's layout hint read and laid out as a scene: ``virbot import-arena`` writes the
``scene.toml`` that :mod:`.loader` reads.

A layout hint (``maps/layout.toml`` of an arena folder, or a file given with ``--layout``;
docs/arenas.md) is written by hand from the arena's map picture: the house size, each room
as a rectangle, the doors (between two rooms, or a room and "outside": where on the wall and
how wide) and, for every location of the published list, its room, where it stands, its
footprint, height, kind (table, counter, cabinet, shelf, seat, sofa, bed, appliance, bin,
lamp, plant, or mark: a place with no body) and the side a person uses it from.

:func:`read_layout` checks the hint against the arena's word lists (every mistake at the
hint's line); :func:`scene_text` lays the scene out: walls on the room boundaries with gaps
at the doors, a furniture kind per location built from the loader's shapes, the place graph
(a node per room, per door and a stop in front of each location; edges room-door-room and
room-stop), every object of the lists on a placement (seeded; one whose category column
names its class first) and the robot's start. The robot, its faces, the avatar, perception,
physics and lights are the kitchen's, read from ``scenes/kitchen/scene.toml`` when the
scene is written, so one file holds them.
"""

from __future__ import annotations

import difflib
import math
import random
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..core.arena import FILES, PLACEMENT, Arena, Word, atom, read_arena, vocabulary_text
from ..core.errors import VirbotError
from ..core.files import display, finite_number, line_of, load_toml
from .loader import house_size, scene_file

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
ROOM_CLEAR = 0.45
"""How far (m) a room's node keeps from walls and furniture."""
REACH = 1.3
"""The highest shelf (m) objects are put on."""
KITCHEN = "kitchen"
"""The scene whose robot, avatar, perception, physics and lights every arena shares."""
SHARED = ("lights", "physics", "avatar", "perception", "robot")
"""The kitchen's tables an arena scene takes as they are (lamps moved with the house size)."""

# Generic objects, by a word of the class's name: (shape, [width, depth, height], mass kg).
OBJECT_SHAPES: tuple[tuple[tuple[str, ...], str, tuple[float, float, float], float], ...] = (
    (("drink", "beverage"), "cylinder", (0.07, 0.07, 0.18), 0.4),
    (("fruit",), "cylinder", (0.08, 0.08, 0.08), 0.2),
    (("dish", "tableware", "kitchenware", "cutlery"), "cylinder", (0.10, 0.10, 0.08), 0.3),
    (("clean", "toiletr"), "cylinder", (0.07, 0.07, 0.20), 0.4),
    (("snack", "sweet", "food"), "box", (0.10, 0.06, 0.14), 0.3),
    (("tool",), "box", (0.10, 0.05, 0.04), 0.4),
    (("stationer",), "box", (0.10, 0.07, 0.03), 0.15),
)
OBJECT_DEFAULT = ("box", (0.08, 0.08, 0.10), 0.2)
OBJECT_COLOURS = ((0.85, 0.25, 0.20), (0.20, 0.55, 0.85), (0.95, 0.75, 0.15), (0.30, 0.70, 0.35),
                  (0.65, 0.35, 0.75), (0.95, 0.55, 0.20), (0.45, 0.75, 0.80), (0.80, 0.45, 0.60))
FURNITURE_COLOURS = {"table": (0.62, 0.45, 0.30), "counter": (0.80, 0.80, 0.76), "cabinet": (0.72, 0.55, 0.36),
                     "shelf": (0.55, 0.38, 0.24), "seat": (0.35, 0.42, 0.58), "sofa": (0.25, 0.35, 0.55),
                     "bed": (0.55, 0.40, 0.28), "appliance": (0.90, 0.91, 0.93), "bin": (0.45, 0.47, 0.50),
                     "lamp": (0.30, 0.30, 0.32), "plant": (0.70, 0.40, 0.25)}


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
            walls = _shared_walls(rects[0], rects[1], size)
            if not walls:
                raise f(f"the {names} share no wall")
            if not any(_on_wall(at, float(width), w) for w in walls):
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


_Segment = tuple[int, float, float, float]
"""A wall segment: axis (0: along x, at y = c; 1: along y, at x = c), c, from, to."""


def _shared_walls(a: tuple[float, float, float, float] | None, b: tuple[float, float, float, float] | None,
                  size: tuple[float, float]) -> list[_Segment]:
    """Where two rooms' rectangles touch (None: the outside, beyond the house's walls)."""
    if a is None:
        a, b = b, a
    assert a is not None
    x0, y0, x1, y1 = a
    if b is None:
        w, d = size
        edges: list[tuple[bool, _Segment]] = [(y0 == 0, (0, 0.0, x0, x1)), (y1 == d, (0, d, x0, x1)),
                                              (x0 == 0, (1, 0.0, y0, y1)), (x1 == w, (1, w, y0, y1))]
        return [seg for on_edge, seg in edges if on_edge]
    bx0, by0, bx1, by1 = b
    out: list[_Segment] = []
    for c in {y for y in (y0, y1) if y in (by0, by1) and (y == y0) != (y == by0)}:
        if min(x1, bx1) - max(x0, bx0) > 1e-6:
            out.append((0, c, max(x0, bx0), min(x1, bx1)))
    for c in {x for x in (x0, x1) if x in (bx0, bx1) and (x == x0) != (x == bx0)}:
        if min(y1, by1) - max(y0, by0) > 1e-6:
            out.append((1, c, max(y0, by0), min(y1, by1)))
    return out


def _on_wall(at: tuple[float, float], width: float, wall: _Segment) -> bool:
    axis, c, s, e = wall
    along, across = (at[0], at[1]) if axis == 0 else (at[1], at[0])
    return abs(across - c) < 1e-6 and along - width / 2 >= s - 1e-6 and along + width / 2 <= e + 1e-6


def _describe(wall: _Segment) -> str:
    axis, c, s, e = wall
    return f"y = {c:g} from x = {s:g} to {e:g}" if axis == 0 else f"x = {c:g} from y = {s:g} to {e:g}"


# ------------------------------------------------------------------------------ laying out

@dataclass(frozen=True)
class _Surface:
    """Where objects rest on a kind: a rectangle of its frame, and on its top or in a shelf."""

    rect: tuple[float, float, float, float]
    shelf: int | None
    """None: on it (the top under the point); else the index of the kind's shelf."""


def _kind(loc: LocationHint) -> tuple[dict[str, Any], list[_Surface]]:
    """The furniture kind of a location (scene.toml fields) and its surfaces for objects."""
    w, d = loc.size
    h = loc.height
    colour = list(FURNITURE_COLOURS[loc.kind])
    whole = (-w / 2, -d / 2, w / 2, d / 2)
    if loc.kind == "table":
        return ({"shape": "table", "size": [w, d, h], "colour": colour, "aim": "top", "top": 0.04,
                 "leg": round(min(0.06, w / 6, d / 6), 3)}, [_Surface(whole, None)])
    if loc.kind in ("counter", "appliance"):
        aim = {"aim": "top"} if loc.kind == "counter" else {}
        return {"shape": "box", "size": [w, d, h], "colour": colour, **aim}, [_Surface(whole, None)]
    if loc.kind in ("cabinet", "shelf"):
        t = 0.03
        levels = max(2, round(h / 0.4)) if loc.kind == "shelf" else (2 if h >= 0.6 else 1)
        boards = [round(h * i / levels, 3) for i in range(1, levels)]
        inside = (-w / 2 + t, -d / 2 + t, w / 2 - t, d / 2 - t)
        kind = {"shape": "cabinet", "size": [w, d, h], "colour": colour, "wall": t, "shelves": boards}
        if loc.kind == "cabinet":
            return kind, [_Surface(whole, None)]
        heights = [t, *boards]
        return kind, [_Surface(inside, i) for i, z in enumerate(heights) if z <= REACH] or [_Surface(inside, 0)]
    if loc.kind == "seat":
        back = h + 0.45
        return ({"shape": "chair", "size": [w, d, back], "colour": colour, "seat_height": h},
                [_Surface((-w / 2, -d / 2, w / 2, d / 2 - 0.05), None)])
    if loc.kind == "sofa":
        back, arm = round(min(0.2, d / 4), 3), round(min(0.15, w / 8), 3)
        return ({"shape": "sofa", "size": [w, d, h + 0.4], "colour": colour, "seat_height": h, "back": back,
                 "arm": arm}, [_Surface((-w / 2 + arm, back - d / 2, w / 2 - arm, d / 2 - back), None)])
    if loc.kind == "bed":
        mattress = round(min(0.12, h / 3), 3)
        parts = [{"box": [0.0, 0.0, (h - mattress) / 2], "size": [w, d, h - mattress]},
                 {"box": [0.0, -0.03, h - mattress / 2], "size": [w - 0.04, d - 0.1, mattress],
                  "colour": [0.93, 0.93, 0.96]},
                 {"box": [0.0, d / 2 - 0.03, (h + 0.35) / 2], "size": [w, 0.06, h + 0.35]}]
        return ({"shape": "parts", "size": [w, d, h + 0.35], "colour": colour, "aim": "top", "parts": parts},
                [_Surface((-w / 2 + 0.04, -d / 2 + 0.04, w / 2 - 0.04, d / 2 - 0.1), None)])
    if loc.kind == "bin":
        r = min(w, d)
        top = _Surface((-r / 3, -r / 3, r / 3, r / 3), None)
        return {"shape": "cylinder", "size": [r, r, h], "colour": colour}, [top]
    if loc.kind == "lamp":
        r = min(w, d)
        parts = [{"cylinder": [0.0, 0.0, 0.015], "size": [0.8 * r, 0.8 * r, 0.03]},
                 {"cylinder": [0.0, 0.0, 0.4 * h], "size": [0.03, 0.03, 0.8 * h]},
                 {"cylinder": [0.0, 0.0, 0.875 * h], "size": [r, r, 0.25 * h], "colour": [0.95, 0.90, 0.75]}]
        return {"shape": "parts", "size": [r, r, h], "colour": colour, "parts": parts}, []
    assert loc.kind == "plant", loc.kind
    r = min(w, d)
    leaves = max(0.3, 0.6 * h)
    parts = [{"cylinder": [0.0, 0.0, h / 2], "size": [r, r, h]},
             {"cylinder": [0.0, 0.0, h + leaves / 2], "size": [0.4 * r, 0.4 * r, leaves], "colour": [0.25, 0.55, 0.25]}]
    return ({"shape": "parts", "size": [r, r, h + leaves], "colour": colour, "parts": parts},
            [_Surface((-0.2 * r, -0.48 * r, 0.2 * r, -0.22 * r), None)])


def _object_kind(cls: str, index: int) -> dict[str, Any]:
    shape, size, mass = next(((s, z, m) for words, s, z, m in OBJECT_SHAPES if any(w in cls for w in words)),
                             OBJECT_DEFAULT)
    return {"shape": shape, "size": list(size), "colour": list(OBJECT_COLOURS[index % len(OBJECT_COLOURS)]),
            "mass": mass}


def _room_node(room: RoomHint, locations: Sequence[LocationHint]) -> tuple[float, float]:
    """Free floor nearest the room's middle: :data:`ROOM_CLEAR` from walls and furniture and
    twice that from the stops and marks (a room's node is somewhere else to be)."""
    x0, y0, x1, y1 = room.rect
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    mine = [loc for loc in locations if loc.room == room.name]
    boxes = [loc.footprint for loc in mine if loc.kind != "mark"]
    spots_taken = [loc.stop if loc.kind != "mark" else loc.at for loc in mine]

    def free(x: float, y: float) -> bool:
        return not any(b[0] - ROOM_CLEAR < x < b[2] + ROOM_CLEAR and b[1] - ROOM_CLEAR < y < b[3] + ROOM_CLEAR
                       for b in boxes) and all(math.dist((x, y), p) >= 2 * ROOM_CLEAR for p in spots_taken)
    nx_, ny_ = int((x1 - x0 - 2 * ROOM_CLEAR) / 0.1), int((y1 - y0 - 2 * ROOM_CLEAR) / 0.1)
    spots = [(x0 + ROOM_CLEAR + 0.1 * i, y0 + ROOM_CLEAR + 0.1 * j) for i in range(nx_ + 1) for j in range(ny_ + 1)]
    spots = [p for p in spots if free(*p)]
    if not spots:
        return cx, cy
    return min(spots, key=lambda p: (round(math.dist(p, (cx, cy)), 6), p))


def _place_objects(layout: Layout, arena: Arena, kinds: Mapping[str, tuple[dict[str, Any], list[_Surface]]],
                   object_kinds: Mapping[str, dict[str, Any]], seed: int) -> list[tuple[str, dict[str, Any]]]:
    """Each object of the lists on a placement, drawn with ``seed``: one whose category column
    names its class when there is one, a free spot on one of its surfaces."""
    rng = random.Random(seed)
    placements = [loc for loc in layout.locations if loc.placement]
    categories = {w.name: w.categories for w in arena.locations}
    taken: dict[tuple[str, int], list[tuple[float, float, float]]] = {}
    out = []
    for obj in arena.objects:
        cls = obj.categories[0]
        size = object_kinds[cls]["size"]
        radius = math.hypot(size[0], size[1]) / 2
        preferred = [p for p in placements if f"stores-{cls}" in categories[p.name]]
        others = [p for p in placements if p not in preferred]
        spot = None
        for loc in [*rng.sample(preferred, len(preferred)), *rng.sample(others, len(others))]:
            surfaces = kinds[loc.name][1]
            for k in rng.sample(range(len(surfaces)), len(surfaces)):
                spot = _free_spot(rng, surfaces[k].rect, radius, taken.setdefault((loc.name, k), []))
                if spot is not None:
                    taken[(loc.name, k)].append((*spot, radius))
                    break
            if spot is not None:
                break
        if spot is None:
            raise VirbotError(f"no free spot left on any placement for the {obj.name} (fewer objects, or larger "
                              "placements)", layout.source)
        x, y = loc.world(*spot)
        surface = surfaces[k]
        where = {"on": loc.name} if surface.shelf is None else {"in": loc.name, "shelf": surface.shelf}
        out.append((obj.name, {"kind": cls, **where, "at": [x, y], "yaw": loc.yaw}))
    return out


def _free_spot(rng: random.Random, rect: tuple[float, float, float, float], radius: float,
               taken: Sequence[tuple[float, float, float]]) -> tuple[float, float] | None:
    x0, y0, x1, y1 = rect[0] + radius + 0.01, rect[1] + radius + 0.01, rect[2] - radius - 0.01, rect[3] - radius - 0.01
    if x1 < x0 or y1 < y0:
        return None
    for _ in range(40):
        x, y = round(rng.uniform(x0, x1), 3), round(rng.uniform(y0, y1), 3)
        if all(math.dist((x, y), (tx, ty)) >= radius + tr + 0.02 for tx, ty, tr in taken):
            return x, y
    return None


def _walls(layout: Layout) -> list[dict[str, Any]]:
    """The outer walls and every wall two rooms share, each with gaps at its doors; a wall
    that is all door (open plan) is left out."""
    w, d = layout.size
    rooms = {r.name: r.rect for r in layout.rooms}
    segments: list[tuple[_Segment, list[DoorHint]]] = [
        ((0, 0.0, 0.0, w), []), ((1, w, 0.0, d), []), ((0, d, 0.0, w), []), ((1, 0.0, 0.0, d), [])]
    names = list(rooms)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            for seg in _shared_walls(rooms[a], rooms[b], layout.size):
                segments.append((seg, [dr for dr in layout.doors if set(dr.rooms) == {a, b}]))
    for door in layout.doors:
        if OUTSIDE in door.rooms:
            for seg, doors in segments[:4]:
                if _on_wall(door.at, door.width, (seg[0], seg[1], 0.0, w if seg[0] == 0 else d)):
                    doors.append(door)
    out = []
    for (axis, c, s, e), doors in segments:
        gaps = []
        for door in doors:
            along = door.at[0] if axis == 0 else door.at[1]
            if _on_wall(door.at, door.width, (axis, c, s, e)):
                gaps.append([max(s, along - door.width / 2), min(e, along + door.width / 2)])
        gaps.sort()
        if sum(g1 - g0 for g0, g1 in gaps) >= e - s - 1e-6:
            continue
        ends = ([s, c], [e, c]) if axis == 0 else ([c, s], [c, e])
        out.append({"from": ends[0], "to": ends[1], **({"gaps": gaps} if gaps else {})})
    return out


def scene_text(layout: Layout, arena: Arena, seed: int = 0) -> str:
    """The arena laid out as a scene.toml (the same layout, arena and seed: the same bytes)."""
    kitchen_path = scene_file(KITCHEN)
    kitchen, _ = load_toml(kitchen_path)
    w, d = layout.size
    kinds = {loc.name: _kind(loc) for loc in layout.locations if loc.kind != "mark"}
    classes = [c.name for c in arena.classes if any(o.categories[0] == c.name for o in arena.objects)]
    object_kinds = {c: _object_kind(c, i) for i, c in enumerate(classes)}
    objects = _place_objects(layout, arena, kinds, object_kinds, seed)
    rooms = {r.name: _room_node(r, layout.locations) for r in layout.rooms}
    inner = [door for door in layout.doors if OUTSIDE not in door.rooms]
    nodes: list[tuple[str, dict[str, Any]]] = [(r, {"at": list(xy), "room": r}) for r, xy in rooms.items()]
    nodes += [(door.name, {"at": list(door.at), "door": True}) for door in inner]
    for loc in layout.locations:
        if loc.kind == "mark":
            nodes.append((loc.name, {"at": list(loc.at), "room": loc.room, "mark": True}))
        else:
            nodes.append((loc.name, {"at": list(loc.stop), "room": loc.room, "stop": loc.name}))
    edges = [[a, b] for door in inner for a, b in ((door.rooms[0], door.name), (door.name, door.rooms[1]))]
    edges += [[loc.room, loc.name] for loc in layout.locations]
    start_room = next((next(r for r in door.rooms if r != OUTSIDE) for door in layout.doors if OUTSIDE in door.rooms),
                      layout.rooms[0].name)
    sx, sy = rooms[start_room]
    start_yaw = round(math.degrees(math.atan2(d / 2 - sy, w / 2 - sx)), 1) if (sx, sy) != (w / 2, d / 2) else 0.0
    house = kitchen["house"]
    shared = {k: kitchen[k] for k in SHARED}
    kw, kd = house["size"]
    shared["lights"] = {**shared["lights"], "lamps": [
        {"position": [p["position"][0] * w / kw, p["position"][1] * d / kd, p["position"][2]], "colour": p["colour"]}
        for p in shared["lights"].get("lamps", [])]}
    top = max(d / (2 * math.tan(math.radians(18))), w / (2 * math.tan(math.radians(18)) * 4 / 3)) * 1.18
    cameras: dict[str, Any] = {
        "house": {"position": [w / 2, d / 2, top], "look_at": [w / 2, d / 2, 0.0], "up": [0.0, 1.0, 0.0], "fov": 36.0},
        "overview": {"position": [w / 2, -0.45 * d, 0.85 * max(w, d)], "look_at": [w / 2, 0.45 * d, 0.0], "fov": 55.0},
        **{n: c for n, c in kitchen["cameras"].items() if c.get("mount")}}

    out = [f"# The RoboCup@Home arena {arena.folder.name}, laid out by `virbot import-arena` from the",
           f"# layout hint {Path(layout.source).name} (docs/arenas.md), objects drawn with seed {seed}. Import",
           "# again rather than editing this file. The robot, its faces, the avatar, perception, physics",
           f"# and lights are those of {display(kitchen_path)} when it was written.",
           "", f"scene = {_value(atom(arena.folder.name) or 'arena')}", ""]
    out += _table("house", {"size": [w, d], **{k: house[k] for k in ("wall_height", "wall_thickness", "floor_colour",
                                                                        "wall_colour") if k in house}})
    out += _rows("rooms", {r.name: {"rect": list(r.rect)} for r in layout.rooms})
    for wall in _walls(layout):
        out += ["[[walls]]", *(f"{k} = {_value(v)}" for k, v in wall.items()), ""]
    for name, (kind, _) in kinds.items():
        out += _table(f"kinds.{name}", kind)
    for cls, kind in object_kinds.items():
        out += _table(f"kinds.{cls}", kind)
    locs = {loc.name: loc for loc in layout.locations}
    out += _rows("furniture", {n: {"kind": n, "room": locs[n].room, "at": list(locs[n].at), "yaw": locs[n].yaw}
                               for n in kinds})
    out += _rows("objects", dict(objects))
    out += _rows("people", {})
    for name in SHARED:
        out += _table(name, shared[name])
    out += _rows("places.nodes", dict(nodes))
    out += _table("places", {"default_radius": 0.35, "edges": edges})
    out += _rows("start", {"robot": {"at": start_room, "yaw": start_yaw}})
    out += _rows("cameras", cameras)
    return "\n".join(out).rstrip("\n") + "\n"


def _table(name: str, spec: Mapping[str, Any]) -> list[str]:
    """``[name]`` and its keys; a sub-table holding lists of tables (the robot's faces) is a
    ``[name.key]`` of its own, a list of tables one item a line."""
    lines, subs = [f"[{name}]"], []
    for k, v in spec.items():
        if isinstance(v, dict) and any(isinstance(x, list) and x and isinstance(x[0], dict) for x in v.values()):
            subs.append((k, v))
        elif isinstance(v, list) and v and isinstance(v[0], (dict, list)):
            lines += [f"{k} = [", *(f"  {_value(x)}," for x in v), "]"]
        else:
            lines.append(f"{k} = {_value(v)}")
    lines.append("")
    for k, v in subs:
        lines += _table(f"{name}.{k}", v)
    return lines


def _rows(name: str, rows: Mapping[str, Any]) -> list[str]:
    """``[name]`` with one inline table a line."""
    return [f"[{name}]", *(f"{k} = {_value(v)}" for k, v in rows.items()), ""]


def _value(v: Any) -> str:
    """A TOML value: numbers rounded to the millimetre, the same text for the same value."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        r = round(v, 3)
        return repr(r + 0.0 if r != 0 else 0.0)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_value(x)}" for k, x in v.items()) + " }" if v else "{}"
    raise TypeError(v)


# ------------------------------------------------------------------------------ importing

@dataclass(frozen=True)
class Imported:
    """What ``virbot import-arena`` wrote."""

    arena: Arena
    layout: Layout | None
    """None when no layout hint was found (only the vocabulary is written)."""
    files: tuple[Path, ...]


def import_arena_scene(folder: Path, out: Path, layout: Path | None = None, seed: int = 0) -> Imported:
    """Read an arena folder and its layout hint (``layout``, else ``folder``/maps/layout.toml
    when there is one) and write the scene ``out``: its vocabulary.toml, and its scene.toml
    when there is a hint. Everything is read and checked before anything is written."""
    arena = read_arena(folder)
    hint = layout if layout is not None else folder / LAYOUT
    if layout is not None and not layout.is_file():
        raise VirbotError("no such layout hint file", display(layout))
    plan = read_layout(hint, arena) if hint.is_file() else None
    scene = scene_text(plan, arena, seed) if plan else None
    out.mkdir(parents=True, exist_ok=True)
    files = [out / "vocabulary.toml"]
    files[0].write_text(vocabulary_text(arena), encoding="utf-8")
    if scene is not None:
        files.append(out / "scene.toml")
        files[1].write_text(scene, encoding="utf-8")
    return Imported(arena, plan, tuple(files))
