"""An arena laid out as a scene: the ``scene.toml`` that ``virbot import-arena`` writes from
the arena's word lists and its layout hint (:mod:`.layout`), and :mod:`.loader` reads.

:func:`scene_text` lays the scene out: walls on the room boundaries with gaps at the doors, a
furniture kind per location built from the loader's shapes, the place graph (a node per room,
per door and a stop in front of each location; edges room-door-room and room-stop), every
object of the lists on a placement (seeded; one whose category column names its class
first) and the robot's start. The robot, its faces, the avatar, perception, physics and
lights are the kitchen's, read from ``scenes/kitchen/scene.toml`` when the scene is written,
so one file holds them.
"""

from __future__ import annotations

import math
import random
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..core.arena import Arena, atom, read_arena, vocabulary_text
from ..core.errors import VirbotError
from ..core.files import display, load_toml
from ..core.vocabulary import USER
from .layout import (
    LAYOUT,
    OUTSIDE,
    DoorHint,
    Layout,
    LocationHint,
    RoomHint,
    Segment,
    on_wall,
    read_layout,
    shared_walls,
)
from .loader import scene_file
from .people import atoms

ROOM_CLEAR = 0.45
"""How far (m) a room's node keeps from walls and furniture."""
REACH = 1.3
"""The highest shelf (m) objects are put on."""
USER_FIGURE = {"eye_height": 1.65, "speed": 1.1, "colour": [0.25, 0.45, 0.6]}
"""The user's figure (the operator: [people] user), metres, m/s and RGB."""
KITCHEN = "kitchen"
"""The scene whose robot, avatar, perception, physics and lights every arena shares."""
SHARED = ("lights", "physics", "avatar", "perception", "robot", "clock")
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
OBJECT_SCALE = (0.75, 1.25)
"""How much an object's width and height differ from its class's (each drawn once per object)."""
OBJECT_COLOURS = ((0.85, 0.25, 0.20), (0.20, 0.55, 0.85), (0.95, 0.75, 0.15), (0.30, 0.70, 0.35),
                  (0.65, 0.35, 0.75), (0.95, 0.55, 0.20), (0.45, 0.75, 0.80), (0.80, 0.45, 0.60))
FURNITURE_COLOURS = {"table": (0.62, 0.45, 0.30), "counter": (0.80, 0.80, 0.76), "cabinet": (0.72, 0.55, 0.36),
                     "shelf": (0.55, 0.38, 0.24), "seat": (0.35, 0.42, 0.58), "sofa": (0.25, 0.35, 0.55),
                     "bed": (0.55, 0.40, 0.28), "appliance": (0.90, 0.91, 0.93), "bin": (0.45, 0.47, 0.50),
                     "lamp": (0.30, 0.30, 0.32), "plant": (0.70, 0.40, 0.25)}


# ------------------------------------------------------------------------------ laying out

@dataclass(frozen=True)
class PersonPin:
    """A person an episode needs at a location (a referee's set-up for one command); what is
    None is drawn as for anyone else (``gesture`` "" is none)."""

    location: str
    name: str | None = None
    pose: str | None = None
    """Kept when the location has furniture for it (a seat to sit on), else the one it has."""
    gesture: str | None = None
    colour: str | None = None
    garment: str | None = None


@dataclass(frozen=True)
class Staging:
    """What one episode needs true at its start, placed before the seeded draw fills the rest."""

    people: tuple[PersonPin, ...] = ()
    objects: tuple[tuple[str, str], ...] = ()
    """(object, placement) pairs: the thing on that placement while it has room."""
    clock: str | None = None
    """When the episode starts (ISO date and time); None: the kitchen's."""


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


PEOPLE = (3, 5)
"""How many of the arena's named people an episode places (drawn with the seed)."""
POSES = {"standing": 3, "sitting": 2, "lying": 1}
"""How often each pose is drawn (a sitting or lying one without a free seat or bed stands)."""
SITS_ON = {"sitting": ("seat", "sofa"), "lying": ("bed", "sofa")}
SITTER = 0.35
"""The seat a sitting person takes from its middle, metres: no object is put there."""


def _place_people(layout: Layout, arena: Arena, user_at: str, seed: int, pins: Sequence[PersonPin] = ()
                  ) -> tuple[dict[str, dict[str, Any]], dict[str, dict[str, Any]]]:
    """([people] rows, [start] rows) of a few of the arena's named people, drawn with
    ``seed`` (their own draw: the objects' stay as they were): each at a location's stop,
    sitting on a seat or sofa, lying on a bed or sofa, or standing at any other location
    (never a mark: the user waits there), facing out of it; a gesture (or none) and clothing
    drawn from the lexicon's atoms (docs/gpsr.md). ``pins`` are placed first, as they say;
    what a pin leaves open is drawn."""
    rng = random.Random(f"people/{seed}")
    words = atoms()
    names = sorted(w.name for w in arena.names)
    free = [loc for loc in layout.locations if loc.kind != "mark" and loc.name != user_at]
    people: dict[str, dict[str, Any]] = {}
    start: dict[str, dict[str, Any]] = {}

    def place(name: str, loc: LocationHint, pose: str, pin: PersonPin | None = None) -> None:
        gesture = rng.choice(["", *words["gesture"]])
        eye_height, speed = round(rng.uniform(1.5, 1.8), 2), round(rng.uniform(0.95, 1.2), 2)
        colour, garment = rng.choice(words["colour"]), rng.choice(words["garment"])
        if pin is not None:
            gesture = gesture if pin.gesture is None else pin.gesture
            colour, garment = pin.colour or colour, pin.garment or garment
        people[name] = {"eye_height": eye_height, "speed": speed, "colour": colour, "garment": garment}
        if arena.questions:  # the quiz question they ask: a draw of its own, the rest stays as drawn
            people[name]["asks"] = random.Random(f"quiz/{seed}/{name}").choice(arena.questions).question
        start[name] = {"at": loc.name, "pose": pose, **({"gesture": gesture} if gesture else {}),
                       "yaw": round((loc.yaw - 90.0 + 180.0) % 360.0 - 180.0, 1)}

    for pin in pins:
        loc = next((x for x in free if x.name == pin.location), None)
        name = pin.name or next((n for n in rng.sample(names, len(names)) if n not in people), None)
        if loc is None or name is None or name in people:
            continue
        fits = [p for p, kinds in SITS_ON.items() if loc.kind in kinds]
        pose = pin.pose if pin.pose in (*fits, "standing") else (fits[0] if fits else "standing")
        free.remove(loc)
        place(name, loc, pose, pin)
    drawn = [n for n in rng.sample(names, min(len(names), rng.randint(*PEOPLE))) if n not in people]
    for name in drawn[:max(0, PEOPLE[1] - len(people)) if pins else len(drawn)]:
        pose = rng.choices(list(POSES), weights=list(POSES.values()))[0]
        spots = [loc for loc in free if loc.kind in SITS_ON.get(pose, ())]
        if not spots:
            pose = "standing"
            spots = [loc for loc in free if loc.kind not in ("seat", "sofa", "bed")] or free
        if not spots:
            break
        loc = rng.choice(spots)
        free.remove(loc)
        place(name, loc, pose)
    return people, start


def _object_kind(cls: str, index: int, name: str) -> dict[str, Any]:
    """An object's own kind: its class's shape and colour, its size and mass the class's scaled
    by a draw of its own name (the same in every episode), so that the biggest or heaviest of
    a class on a table is one thing, as with real objects; the mass goes with the volume."""
    shape, size, mass = next(((s, z, m) for words, s, z, m in OBJECT_SHAPES if any(w in cls for w in words)),
                             OBJECT_DEFAULT)
    rng = random.Random(f"object-size/{name}")
    wide, tall = rng.uniform(*OBJECT_SCALE), rng.uniform(*OBJECT_SCALE)
    own = [round(size[0] * wide, 3), round(size[1] * wide, 3), round(size[2] * tall, 3)]
    return {"shape": shape, "size": own, "colour": list(OBJECT_COLOURS[index % len(OBJECT_COLOURS)]),
            "mass": round(mass * wide * wide * tall, 3)}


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
                   object_kinds: Mapping[str, dict[str, Any]], seed: int,
                   pins: Mapping[str, str] | None = None,
                   seated: Mapping[str, str] | None = None) -> list[tuple[str, dict[str, Any]]]:
    """Each object of the lists on a placement, drawn with ``seed``: one whose category column
    names its class when there is one, a free spot on one of its surfaces. ``pins`` (object ->
    placement) go first, on their placement while it has room. ``seated`` (location -> sitting
    or lying): nothing goes where someone sits (the middle of the seat) or lies (all of it)."""
    rng = random.Random(seed)
    placements = [loc for loc in layout.locations if loc.placement]
    categories = {w.name: w.categories for w in arena.locations}
    taken: dict[tuple[str, int], list[tuple[float, float, float]]] = {}
    for name, pose in (seated or {}).items():
        for k, surface in enumerate(kinds[name][1] if name in kinds else []):
            x0, y0, x1, y1 = surface.rect
            reach = math.hypot(x1 - x0, y1 - y0) if pose == "lying" else SITTER
            taken[(name, k)] = [((x0 + x1) / 2, (y0 + y1) / 2, reach)]
    pins = pins or {}
    out = []
    for obj in sorted(arena.objects, key=lambda o: o.name not in pins) if pins else arena.objects:
        cls = obj.categories[0]
        size = object_kinds[obj.name]["size"]
        radius = math.hypot(size[0], size[1]) / 2
        preferred = [p for p in placements if f"stores-{cls}" in categories[p.name]]
        others = [p for p in placements if p not in preferred]
        pinned = [p for p in placements if p.name == pins.get(obj.name)]
        spot = None
        for loc in [*pinned, *rng.sample(preferred, len(preferred)), *rng.sample(others, len(others))]:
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
        out.append((obj.name, {"kind": obj.name, **where, "at": [x, y], "yaw": loc.yaw}))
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
    segments: list[tuple[Segment, list[DoorHint]]] = [
        ((0, 0.0, 0.0, w), []), ((1, w, 0.0, d), []), ((0, d, 0.0, w), []), ((1, 0.0, 0.0, d), [])]
    names = list(rooms)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            for seg in shared_walls(rooms[a], rooms[b], layout.size):
                segments.append((seg, [dr for dr in layout.doors if set(dr.rooms) == {a, b}]))
    for door in layout.doors:
        if OUTSIDE in door.rooms:
            for seg, doors in segments[:4]:
                if on_wall(door.at, door.width, (seg[0], seg[1], 0.0, w if seg[0] == 0 else d)):
                    doors.append(door)
    out = []
    for (axis, c, s, e), doors in segments:
        gaps = []
        for door in doors:
            along = door.at[0] if axis == 0 else door.at[1]
            if on_wall(door.at, door.width, (axis, c, s, e)):
                gaps.append([max(s, along - door.width / 2), min(e, along + door.width / 2)])
        gaps.sort()
        if sum(g1 - g0 for g0, g1 in gaps) >= e - s - 1e-6:
            continue
        ends = ([s, c], [e, c]) if axis == 0 else ([c, s], [c, e])
        out.append({"from": ends[0], "to": ends[1], **({"gaps": gaps} if gaps else {})})
    return out


def scene_text(layout: Layout, arena: Arena, seed: int = 0, staging: Staging | None = None) -> str:
    """The arena laid out as a scene.toml (the same layout, arena, seed and staging: the same
    bytes). ``staging`` is what an episode needs to be true before the robot starts."""
    staging = staging or Staging()
    kitchen_path = scene_file(KITCHEN)
    kitchen, _ = load_toml(kitchen_path)
    w, d = layout.size
    kinds = {loc.name: _kind(loc) for loc in layout.locations if loc.kind != "mark"}
    classes = [c.name for c in arena.classes if any(o.categories[0] == c.name for o in arena.objects)]
    object_kinds = {o.name: _object_kind(o.categories[0], classes.index(o.categories[0]), o.name)
                    for o in arena.objects}
    nodes, edges, start = _place_graph(layout)
    user = _user_start(layout, start)
    people, people_start = _place_people(layout, arena, user["at"], seed, staging.people)
    seated = {st["at"]: st["pose"] for st in people_start.values() if st["pose"] in SITS_ON}
    objects = _place_objects(layout, arena, kinds, object_kinds, seed, dict(staging.objects), seated)
    house = kitchen["house"]
    out = [f"# The RoboCup@Home arena {arena.folder.name}, laid out by `virbot import-arena` from the",
           f"# layout hint {Path(layout.source).name} (docs/arenas.md), objects and people drawn with seed {seed}"
           + (", set up for one GPSR episode (virbot gpsr)." if staging.objects or staging.people else "."),
           "# Import again rather than editing this file. The robot, its faces, the avatar, perception,",
           f"# physics and lights are those of {display(kitchen_path)} when it was written.",
           "", f"scene = {_value(atom(arena.folder.name) or 'arena')}",
           "# The Schank scripts (scripts_cd/NAME.cd) the scene uses: the kitchen's speak of its food",
           "# and rooms, not of this arena's words. Name one here once it fits them (docs/arenas.md).",
           "scripts = []", ""]
    out += _table("house", {"size": [w, d], **{k: house[k] for k in ("wall_height", "wall_thickness", "floor_colour",
                                                                        "wall_colour") if k in house}})
    out += _rows("rooms", {r.name: {"rect": list(r.rect)} for r in layout.rooms})
    for wall in _walls(layout):
        out += ["[[walls]]", *(f"{k} = {_value(v)}" for k, v in wall.items()), ""]
    for name, (kind, _) in kinds.items():
        out += _table(f"kinds.{name}", kind)
    for obj, kind in object_kinds.items():
        out += _table(f"kinds.{obj}", kind)
    locs = {loc.name: loc for loc in layout.locations}
    out += _rows("furniture", {n: {"kind": n, "room": locs[n].room, "at": list(locs[n].at), "yaw": locs[n].yaw}
                               for n in kinds})
    out += _rows("objects", dict(objects))
    out += _rows("people", {USER: dict(USER_FIGURE), **people})
    shared = _shared(kitchen, layout.size)
    if staging.clock:
        shared["clock"] = {"start": staging.clock}
    for name, table in shared.items():
        out += _table(name, table)
    for question in arena.questions:
        out += ["[[quiz]]", f"question = {_value(question.question)}", f"answer = {_value(question.answer)}", ""]
    out += _rows("places.nodes", dict(nodes))
    out += _table("places", {"default_radius": 0.35, "edges": edges})
    out += _rows("start", {"robot": start, USER: user, **people_start})
    out += _rows("cameras", _cameras(kitchen, layout.size))
    return "\n".join(out).rstrip("\n") + "\n"


def _place_graph(layout: Layout) -> tuple[list[tuple[str, dict[str, Any]]], list[list[str]], dict[str, Any]]:
    """(nodes, edges, the robot's start): a node per room, per door between rooms, a stop per
    location (a node per mark); edges room-door-room and room-stop. The robot starts in the
    room the first outside door opens into, turned towards the middle of the house."""
    w, d = layout.size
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
    room = next((next(r for r in door.rooms if r != OUTSIDE) for door in layout.doors if OUTSIDE in door.rooms),
                layout.rooms[0].name)
    sx, sy = rooms[room]
    yaw = round(math.degrees(math.atan2(d / 2 - sy, w / 2 - sx)), 1) if (sx, sy) != (w / 2, d / 2) else 0.0
    return nodes, edges, {"at": room, "yaw": yaw}


def _user_start(layout: Layout, robot: Mapping[str, Any]) -> dict[str, Any]:
    """Where the user (the operator who gives the commands) starts: at the arena's entrance,
    the mark in the robot's start room nearest the first outside door (Tlalpan2026's front
    door, Eindhoven2024's entrance), turned towards the room's middle; with no mark there,
    the robot's start room, as the robot."""
    room = robot["at"]
    door = next((d.at for d in layout.doors if OUTSIDE in d.rooms and room in d.rooms), None)
    marks = [loc for loc in layout.locations if loc.kind == "mark" and loc.room == room]
    if door is None or not marks:
        return {"at": room, "yaw": robot["yaw"]}
    mark = min(marks, key=lambda loc: (math.dist(loc.at, door), loc.name))
    rect = next(r.rect for r in layout.rooms if r.name == room)
    cx, cy = (rect[0] + rect[2]) / 2, (rect[1] + rect[3]) / 2
    return {"at": mark.name, "yaw": round(math.degrees(math.atan2(cy - mark.at[1], cx - mark.at[0])), 1)}


def _shared(kitchen: Mapping[str, Any], size: tuple[float, float]) -> dict[str, Any]:
    """The kitchen's tables every arena shares (:data:`SHARED`), its lamps moved with the size."""
    shared = {k: kitchen[k] for k in SHARED}
    (w, d), (kw, kd) = size, kitchen["house"]["size"]
    shared["lights"] = {**shared["lights"], "lamps": [
        {"position": [p["position"][0] * w / kw, p["position"][1] * d / kd, p["position"][2]], "colour": p["colour"]}
        for p in shared["lights"].get("lamps", [])]}
    return shared


def _cameras(kitchen: Mapping[str, Any], size: tuple[float, float]) -> dict[str, Any]:
    """From above (the whole house in a 4:3 picture, as the kitchen's), from the south over
    the walls, and the kitchen's cameras that ride on the robot and the user."""
    w, d = size
    half = math.tan(math.radians(18))
    top = max(d / (2 * half), w / (2 * half * 4 / 3)) * 1.18
    return {"house": {"position": [w / 2, d / 2, top], "look_at": [w / 2, d / 2, 0.0], "up": [0.0, 1.0, 0.0],
                      "fov": 36.0},
            "overview": {"position": [w / 2, -0.45 * d, 0.85 * max(w, d)], "look_at": [w / 2, 0.45 * d, 0.0],
                         "fov": 55.0},
            **{n: c for n, c in kitchen["cameras"].items() if c.get("mount")}}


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
