"""A session as two PNG plots, drawn with OpenCV: a timeline of the event stream, and the
house from above with where the user and the robot went.

:func:`timeline` reads the events only: one row a subsystem, each event a mark or a box (an
utterance from its start to its end, a robot act from its sub-task to its end, a goal from
taken to done), labelled in staggered lanes so that labels never overprint (one that finds
no room is shortened, or left out and its mark kept). :func:`paths` draws the scene's walls,
furniture and place names, the user's head path from the pose records, the robot's path and
the pointing rays (ATTEND percepts' ``hit``, from the hand at that instant).

:class:`PlotRecorder` gathers both from a running session without changing it: it hears the
event stream (``on_event``) and watches the Sim (:class:`~.watch.Watched`), so the robot's
path is the one the simulation drove, sampled every frame, idle steps after the user's
trajectory included. :func:`figures` draws a benchmark's table as bars (each figure's value,
its goal, met or missed); ``--plot FILE.png`` of a benchmark writes it. The same input gives
the same PNG bytes.
"""

from __future__ import annotations

import bisect
import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, cast

import cv2
import numpy as np

from ..core.cd import CD
from ..core.events import Event, Source
from ..core.geometry import Point
from ..core.images import save_png
from ..house.model import Room
from ..house.scene import Scene
from ..house.trajectory import PoseRecord
from .watch import UserPose, Watched

if TYPE_CHECKING:
    from ..app.house import House
    from ..house.sim import Sim

RGB = tuple[int, int, int]

ROWS: tuple[tuple[Source, RGB], ...] = (
    (Source.SPEECH, (40, 105, 200)),
    (Source.LANGUAGE, (125, 75, 185)),
    (Source.PERCEPTION, (15, 145, 135)),
    (Source.FUSION, (205, 70, 150)),
    (Source.SCRIPT, (105, 140, 15)),
    (Source.PLANNER, (95, 100, 115)),
    (Source.ROBOT, (235, 125, 15)),
    (Source.SAY, (210, 45, 45)),
    (Source.ANSWER, (150, 95, 35)),
)
"""The timeline's rows, top to bottom, and the RGB each row's marks are drawn in."""
ROW_NAMES = {Source.SPEECH: "speech", Source.LANGUAGE: "language", Source.PERCEPTION: "gestures",
             Source.FUSION: "fusion", Source.SCRIPT: "script", Source.PLANNER: "planner", Source.ROBOT: "robot acts",
             Source.SAY: "robot says", Source.ANSWER: "answers"}
FAILED: RGB = (200, 30, 30)
"""The outline of a robot act or goal that failed."""
USER: RGB = (40, 105, 200)
ROBOT: RGB = (235, 125, 15)
RAY: RGB = (215, 30, 30)
BACKGROUND: RGB = (255, 255, 255)
SHADE: RGB = (246, 246, 248)
"""Every other timeline row's background."""
GRID: RGB = (222, 222, 226)
MARK: RGB = (120, 120, 130)
"""A time drawn across the rows (``timeline``'s ``marks``)."""
LEADER: RGB = (200, 200, 204)
"""The line from a mark down to its label."""

FONT = cv2.FONT_HERSHEY_SIMPLEX
TEXT = 0.4
"""The labels' font scale (about 9 px high)."""
LANES = 3
"""Label lanes under each row's marks."""
MIN_CHARS = 6
"""A label shortened to fewer characters than this is left out instead."""


# ---------------------------------------------------------------------------- the timeline

@dataclass(frozen=True)
class TimelineLayout:
    """Where the timeline draws: pixels, the time axis from 0 to ``span`` seconds."""

    width: int = 1600
    height: int = 600
    span: float = 60.0
    """Seconds the axis covers."""
    left: int = 112
    right: int = 16
    top: int = 46
    bottom: int = 36

    @property
    def row_height(self) -> float:
        return (self.height - self.top - self.bottom) / len(ROWS)

    def row(self, i: int) -> tuple[int, int]:
        """The pixel rows of timeline row ``i`` (top, bottom exclusive)."""
        return round(self.top + i * self.row_height), round(self.top + (i + 1) * self.row_height)

    def x(self, t: float) -> int:
        """The pixel column of time ``t``."""
        return round(self.left + (self.width - self.left - self.right) * min(max(t, 0.0), self.span) / self.span)


@dataclass(frozen=True)
class _Item:
    """One mark or box of a row."""

    t0: float
    t1: float | None
    """The box's end (None: a mark at ``t0``)."""
    label: str = ""
    minor: bool = False
    """A label shown only when nothing else at the same instant has one."""
    failed: bool = False
    hollow: bool = False
    """Drawn as an outline: a script step only evidenced, not yet observed."""


def timeline(events: Sequence[Event], out: Path, title: str = "session timeline",
             size: tuple[int, int] = (1600, 600), marks: Sequence[tuple[float, str]] = ()) -> Path:
    """Write the session's timeline PNG to ``out`` (its folder made): one row a subsystem,
    each event a mark or a box on one time axis; world facts are left out. ``marks``: times
    to draw across every row, each with its words (the user's last frame, say)."""
    items = _items(events)
    end = max([0.0, *(e.t for e in events), *(i.t1 for its in items.values() for i in its if i.t1 is not None)])
    lay = TimelineLayout(size[0], size[1], _span(end))
    img = np.full((lay.height, lay.width, 3), BACKGROUND, np.uint8)
    for i in range(len(ROWS)):
        y0, y1 = lay.row(i)
        if i % 2:
            img[y0:y1, :] = SHADE
    _axis(img, lay)
    for t, words in marks:
        x = lay.x(t)
        for y in range(lay.top, lay.height - lay.bottom, 8):
            cv2.line(img, (x, y), (x, min(y + 4, lay.height - lay.bottom)), MARK, 1)
        (w, _), _ = cv2.getTextSize(words, FONT, TEXT, 1)
        _text(img, words, (min(x + 4, lay.width - lay.right - w), lay.top - 6), (90, 90, 100))
    _text(img, title, (lay.left, 22), (20, 20, 20), 0.6)
    for i, (source, colour) in enumerate(ROWS):
        y0, y1 = lay.row(i)
        cv2.rectangle(img, (8, y0 + 8), (18, y0 + 18), colour, -1)
        _text(img, ROW_NAMES[source], (24, y0 + 17), (40, 40, 40), 0.45)
        _row(img, lay, y0, y1, items.get(source, []), colour, SHADE if i % 2 else BACKGROUND)
    save_png(img, out)
    return out


def _span(end: float) -> float:
    """The axis's length: the session's end, rounded up to the next whole 5 s."""
    return max(5.0, math.ceil((end + 0.5) / 5.0) * 5.0)


def _axis(img: np.ndarray, lay: TimelineLayout) -> None:
    step = next(s for s in (1, 2, 5, 10, 20, 30, 60, 120, 300, 600, 1200, 3600) if lay.span / s <= 16)
    y = lay.height - lay.bottom
    cv2.line(img, (lay.left, y), (lay.width - lay.right, y), (60, 60, 60), 1)
    minor = step / 5 if step >= 5 else None
    if minor:
        for k in range(int(lay.span / minor) + 1):
            cv2.line(img, (lay.x(k * minor), y), (lay.x(k * minor), y + 3), (120, 120, 120), 1)
    for k in range(int(lay.span / step) + 1):
        t = k * step
        x = lay.x(t)
        cv2.line(img, (x, lay.top), (x, y), GRID, 1)
        cv2.line(img, (x, y), (x, y + 6), (60, 60, 60), 1)
        label = f"{t:g}"
        (w, _), _ = cv2.getTextSize(label, FONT, TEXT, 1)
        _text(img, label, (x - w // 2, y + 19), (40, 40, 40))
    (w, _), _ = cv2.getTextSize("seconds", FONT, TEXT, 1)
    _text(img, "seconds", (lay.width - lay.right - w, lay.height - 4), (40, 40, 40))


def _row(img: np.ndarray, lay: TimelineLayout, y0: int, y1: int, items: Sequence[_Item], colour: RGB,
         ground: RGB) -> None:
    """Boxes and marks in the row's band, labels inside a box that holds them, else in the
    first lane below with room (as many lanes as the row's height holds, at most LANES);
    lane labels go on last, on ``ground``, so no leader line runs through their words."""
    band0, band1 = y0 + 3, y0 + 17
    dark = tuple(int(c * 0.55) for c in colour)
    lane_y = [y for y in (band1 + 11 * (k + 1) for k in range(LANES)) if y + 3 < y1]
    lanes = len(lane_y)
    ends = [-10**6] * lanes
    below: list[tuple[str, int, int, int]] = []
    """(words, x, baseline, the mark's x) of each label in a lane."""
    limit = lay.width - 4
    light = tuple(round(c + (255 - c) * 0.35) for c in colour)
    boxes = 0
    for group in _grouped(items, lay):
        first = group[0]
        x0 = lay.x(first.t0)
        label = _label(group)
        boxed = first.t1 is not None
        if boxed:
            assert first.t1 is not None
            x1 = max(x0 + 3, lay.x(first.t1) - 1)  # a pixel apart from the box after it
            shade = light if boxes % 2 else colour
            cv2.rectangle(img, (x0, band0), (x1, band1), shade, -1)
            boxes += 1
            if first.failed:
                cv2.rectangle(img, (x0, band0), (x1, band1), FAILED, 2)
            fits = _fit(label, x1 - x0 - 6)
            if label and fits == label:
                _text(img, label, (x0 + 3, band1 - 4), (255, 255, 255) if shade == colour else dark)
                continue
        else:
            pts = np.array([(x0, band0), (x0 + 5, (band0 + band1) // 2), (x0, band1), (x0 - 5, (band0 + band1) // 2)])
            if all(i.hollow for i in group):
                cv2.polylines(img, [pts], True, colour, 2, cv2.LINE_AA)
            else:
                cv2.fillConvexPoly(img, pts, colour, cv2.LINE_AA)
            if any(i.failed for i in group):
                cv2.polylines(img, [pts], True, FAILED, 2, cv2.LINE_AA)
        if not label or not lanes:
            continue
        (w, _), _ = cv2.getTextSize(label, FONT, TEXT, 1)
        at = min(x0 - 2 if not boxed else x0, limit - w)
        lane = next((k for k in range(lanes) if ends[k] + 6 <= at), None)
        text = label
        if lane is None:  # no lane has room for all of it: the one with most room takes what fits
            lane = min(range(lanes), key=lambda k: ends[k])
            at = max(ends[lane] + 6, x0 - 2)
            text = _fit(label, _room(items, group, lay, limit) - at)
            if len(text) < MIN_CHARS:
                continue
            (w, _), _ = cv2.getTextSize(text, FONT, TEXT, 1)
        ends[lane] = at + w
        below.append((text, at, lane_y[lane], x0))
    for _, _, y, x in below:
        cv2.line(img, (x, band1 + 1), (x, y - 10), LEADER, 1)
    for text, x, y, _ in below:  # every ground first: none covers the tails of the lane above
        (w, h), _ = cv2.getTextSize(text, FONT, TEXT, 1)
        cv2.rectangle(img, (x - 1, y - h), (x + w + 1, y + 2), ground, -1)
    for text, x, y, _ in below:
        _text(img, text, (x, y), dark)


def _room(items: Sequence[_Item], group: Sequence[_Item], lay: TimelineLayout, limit: int) -> int:
    """How far right a label squeezed into a busy lane may run: up to the next mark after it."""
    after = [lay.x(i.t0) for i in items if i.t0 > group[-1].t0 and lay.x(i.t0) > lay.x(group[0].t0) + 2]
    return min([limit, *after]) - 4


def _grouped(items: Sequence[_Item], lay: TimelineLayout) -> list[list[_Item]]:
    """Marks at (nearly) one pixel column become one mark with one label; boxes stay alone."""
    out: list[list[_Item]] = []
    for it in sorted(items, key=lambda i: i.t0):
        last = out[-1] if out else None
        if (last is not None and it.t1 is None and last[0].t1 is None
                and lay.x(it.t0) - lay.x(last[0].t0) <= 3):
            last.append(it)
        else:
            out.append([it])
    return out


def _label(group: Sequence[_Item]) -> str:
    major = [i.label for i in group if i.label and not i.minor]
    labels = major or [i.label for i in group if i.label]
    return " / ".join(dict.fromkeys(labels))


def _fit(label: str, width: int) -> str:
    """The label, or as much of it as ``width`` pixels hold, ending in '..'."""
    if cv2.getTextSize(label, FONT, TEXT, 1)[0][0] <= width:
        return label
    for n in range(len(label) - 1, 0, -1):
        cut = label[:n].rstrip() + ".."
        if cv2.getTextSize(cut, FONT, TEXT, 1)[0][0] <= width:
            return cut
    return ""


def _text(img: np.ndarray, text: str, at: tuple[int, int], colour: Sequence[int], scale: float = TEXT) -> None:
    cv2.putText(img, _ascii(text), at, FONT, scale, tuple(int(c) for c in colour), 1, cv2.LINE_AA)


def _ascii(text: str) -> str:
    """Hershey fonts draw ASCII only."""
    return text.encode("ascii", "replace").decode("ascii")


def _items(events: Sequence[Event]) -> dict[Source, list[_Item]]:
    """Each event as the mark or box of its row."""
    rows: dict[Source, list[_Item]] = {s: [] for s, _ in ROWS}
    started = 0.0  # the latest sub-task the planner gave the body: a robot act starts there
    goal: tuple[int, str] | None = None
    """The goal under way: its box's index in the row, its CD."""
    for e in events:
        source = Source(e.source)
        if source == Source.SPEECH:
            nbest = e.data.get("nbest") or []
            end = e.data.get("end")
            words = f'"{nbest[0][0]}"' if nbest else "(nothing heard)"
            rows[source].append(_Item(e.t, float(end) if isinstance(end, (int, float)) and end > e.t else None, words))
        elif source in (Source.LANGUAGE, Source.PERCEPTION, Source.FUSION):
            if e.cd is not None:
                rows[source].append(_Item(e.t, None, short_cd(e.cd)))
            else:
                chose = re.match(r"chose '(.*?)'", e.text)
                rows[source].append(_Item(e.t, None, f"'{chose.group(1)}'" if chose else "", minor=True))
        elif source == Source.SCRIPT:
            rows[source].append(_script_item(e))
        elif source == Source.PLANNER:
            if e.cd is not None and e.text == "goal":
                goal = (len(rows[source]), str(e.cd))
                rows[source].append(_Item(e.t, e.t, short_cd(e.cd)))
            elif e.text.startswith("goal ") and "goal" in e.data:
                ok = bool(e.data.get("ok", True))
                if goal is not None and goal[1] == e.data["goal"]:  # the goal under way ends: its box spans it
                    box = rows[source][goal[0]]
                    rows[source][goal[0]] = _Item(box.t0, e.t, box.label, failed=not ok)
                    goal = None
                else:  # a goal dropped before it began
                    rows[source].append(_Item(e.t, None, e.text.split(":")[0], failed=not ok))
            elif e.cd is not None:
                started = e.t
        elif source == Source.ROBOT:
            rows[source].append(_Item(min(started, e.t), e.t, short_act(e.text), failed=not e.data.get("ok", True)))
            started = e.t
        elif source in (Source.SAY, Source.ANSWER):
            said = e.text or (str(e.cd.get("OBJECT")).strip('"') if e.cd is not None else "")
            rows[source].append(_Item(e.t, None, f'"{said}"'))
    return rows


def _script_item(e: Event) -> _Item:
    step = e.data.get("step")
    status = e.data.get("status", "")
    if step and status == "evidence":
        return _Item(e.t, None, f"{step}?", hollow=True)
    if step and e.data.get("goal"):
        return _Item(e.t, None, f"{step} (due)")
    if step:
        return _Item(e.t, None, str(step))
    words = e.text.split()
    return _Item(e.t, None, " ".join(words[:2]))


def short_cd(cd: CD) -> str:
    """A CD in a few words for a label: ``ATRANS milk -> mother``; the object left out when it
    is the actor (a person walking) or a body part (a hand pointing, the eyes)."""
    actor, obj, to = (cd.get(s) for s in ("ACTOR", "OBJECT", "TO"))
    words = [cd.primitive]
    if isinstance(obj, CD):
        words.append(obj.primitive)
    elif obj != "NIL" and obj != actor and obj not in ("hand", "eyes"):
        words.append(str(obj))
    if not isinstance(to, CD) and to != "NIL":
        words += ["->", str(to)]
    return " ".join(words)


def short_act(text: str) -> str:
    """A micro-instruction in a few words: ``(move robot kitchen counter) ...`` is
    ``move counter``; the robot, its eyes and its hand are left out."""
    inner = text[text.find("(") + 1:text.find(")")] if "(" in text and ")" in text else text
    words = inner.split()
    if not words:
        return text
    op, rest = words[0], [w for w in words[1:] if w not in ("robot", "eyes", "robot-hand")]
    if op in ("move", "look") and rest:
        rest = rest[-1:]
    return " ".join([op, *rest])


# ---------------------------------------------------------------------------- the paths

@dataclass(frozen=True)
class PathLayout:
    """How the house maps onto the picture: ``scale`` pixels a metre, y up the picture."""

    size: tuple[float, float]
    """The house, metres (x, y)."""
    scale: float = 100.0
    margin: int = 24
    top: int = 40
    bottom: int = 44

    @property
    def width(self) -> int:
        return round(self.size[0] * self.scale) + 2 * self.margin

    @property
    def height(self) -> int:
        return round(self.size[1] * self.scale) + self.top + self.bottom

    def px(self, xy: Point) -> tuple[int, int]:
        """The pixel of a point on the floor (metres)."""
        return (round(self.margin + float(xy[0]) * self.scale),
                round(self.top + (self.size[1] - float(xy[1])) * self.scale))


Track = Sequence[tuple[float, float, float]]
"""A path sampled in time: (t seconds, x metres, y metres)."""


def paths(scene: Scene, poses: Sequence[PoseRecord], events: Sequence[Event], out: Path,
          robot_path: Track | None = None, title: str = "paths", scale: float = 100.0) -> Path:
    """Write the top-down path plot PNG to ``out`` (its folder made): the house, the user's
    head path, the robot's path (``robot_path`` as sampled; without it, rebuilt from the
    robot's moves place to place, straight, its detours unknown) and the pointing rays."""
    lay = PathLayout(scene.size, scale)
    img = np.full((lay.height, lay.width, 3), BACKGROUND, np.uint8)
    _house(img, lay, scene)
    robot = list(robot_path) if robot_path is not None else _moves(scene, events)
    user = [(p.t, float(p.head.p[0]), float(p.head.p[1])) for p in poses]
    _track(img, lay, robot, ROBOT, 5)
    _track(img, lay, user, USER, 2)
    taken: list[tuple[int, int]] = []
    for track, colour in ((user, USER), (robot, ROBOT)):
        _ticks(img, lay, track, colour, taken)
    for hand, hit in rays(poses, events):
        cv2.line(img, lay.px(hand), lay.px(hit), RAY, 2, cv2.LINE_AA)
        cv2.circle(img, lay.px(hand), 3, RAY, -1, cv2.LINE_AA)
        cv2.circle(img, lay.px(hit), 6, RAY, -1, cv2.LINE_AA)
    for track, colour in ((robot, ROBOT), (user, USER)):  # the user's on top where both ended in one place
        if track:
            _start(img, lay.px(track[0][1:]), colour)
            _end(img, lay.px(track[-1][1:]), colour)
    _text(img, title, (lay.margin, 26), (20, 20, 20), 0.6)
    _legend(img, lay)
    save_png(img, out)
    return out


def rays(poses: Sequence[PoseRecord], events: Sequence[Event]) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """Each pointing the user made (an ATTEND percept with a hit) as (hand, hit) on the floor,
    metres: the hand where the pose records had it at that instant."""
    times = [p.t for p in poses]
    out = []
    for e in events:
        if e.source != Source.PERCEPTION or e.cd is None or e.cd.primitive != "ATTEND" or "hit" not in e.data:
            continue
        if not poses:
            continue
        pose = poses[max(0, bisect.bisect_right(times, e.t + 1e-9) - 1)]
        hand = pose.hands[str(e.data.get("hand", "right"))].p
        hit = e.data["hit"]
        out.append(((float(hand[0]), float(hand[1])), (float(hit[0]), float(hit[1]))))
    return out


def _moves(scene: Scene, events: Sequence[Event]) -> list[tuple[float, float, float]]:
    """The robot's path from its moves alone: its start, then each place a move reached."""
    start = scene.start.get("robot")
    out = [(0.0, *scene.places[start.at].xy)] if start is not None and start.at in scene.places else []
    for e in events:
        words = short_act(e.text).split() if e.source == Source.ROBOT else []
        if words and words[0] == "move" and e.data.get("ok", True) and words[-1] in scene.places:
            out.append((e.t, *scene.places[words[-1]].xy))
    return out


def _house(img: np.ndarray, lay: PathLayout, scene: Scene) -> None:
    """Rooms, furniture, walls, names: in that order, so walls cover what touches them."""
    for i, room in enumerate(scene.rooms):
        x0, y0, x1, y1 = room.rect
        shade = (250, 248, 242) if i % 2 else (243, 241, 234)
        cv2.rectangle(img, lay.px((x0, y1)), lay.px((x1, y0)), shade, -1)
    for f in scene.furniture.values():
        w, d, _ = f.kind.size
        corners = [f.pose.transform((sx * w / 2, sy * d / 2, 0.0)) for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
        pts = np.array([lay.px(c) for c in corners], np.int32)
        cv2.fillConvexPoly(img, pts, (226, 216, 196), cv2.LINE_AA)
        cv2.polylines(img, [pts], True, (160, 140, 110), 1, cv2.LINE_AA)
    half = scene.wall_thickness / 2
    for wall in scene.walls:
        for x0, y0, x1, y1 in wall.pieces():
            cv2.rectangle(img, lay.px((x0 - half, y1 + half)), lay.px((x1 + half, y0 - half)), (70, 70, 76), -1)
    for p in scene.places.values():
        cv2.circle(img, lay.px(p.xy), 2, (150, 150, 150), -1, cv2.LINE_AA)
    for f in scene.furniture.values():
        (w, h), _ = cv2.getTextSize(f.name, FONT, 0.38, 1)
        x, y = lay.px(f.pose.p)
        x = min(max(x - w // 2, lay.margin + 4), lay.width - lay.margin - w - 4)
        _text(img, f.name, (x, y + h // 2), (110, 95, 70), 0.38)
    named = {r.name for r in scene.rooms} | {f.name for f in scene.furniture.values()}
    for p in scene.places.values():
        if p.name not in named and not p.door:  # a place with no furniture or room to name it (a mark)
            x, y = lay.px(p.xy)
            _text(img, p.name, (x + 5, y - 4), (120, 120, 120), 0.38)
    for room in scene.rooms:
        _text(img, room.name, _room_corner(lay, scene, room), (85, 85, 95), 0.55)


def _room_corner(lay: PathLayout, scene: Scene, room: Room) -> tuple[int, int]:
    """Where a room's name goes: the first of its corners (top left, bottom left, top right,
    bottom right) with no furniture under the words."""
    (w, h), _ = cv2.getTextSize(room.name, FONT, 0.55, 1)
    x0, y0 = lay.px((room.rect[0], room.rect[3]))
    x1, y1 = lay.px((room.rect[2], room.rect[1]))
    pad = round(scene.wall_thickness * lay.scale / 2) + 5
    spots = [(x0 + pad, y0 + pad + h), (x0 + pad, y1 - pad), (x1 - pad - w, y0 + pad + h), (x1 - pad - w, y1 - pad)]
    boxes = []
    for f in scene.furniture.values():
        fw, fd, _ = f.kind.size
        corners = [lay.px(f.pose.transform((sx * fw / 2, sy * fd / 2, 0.0))) for sx in (-1, 1) for sy in (-1, 1)]
        xs, ys = [c[0] for c in corners], [c[1] for c in corners]
        boxes.append((min(xs), min(ys), max(xs), max(ys)))
    for x, y in spots:
        if not any(x - 2 < bx1 and bx0 < x + w + 2 and y - h - 2 < by1 and by0 < y + 4 for bx0, by0, bx1, by1 in boxes):
            return x, y
    return spots[0]


def _track(img: np.ndarray, lay: PathLayout, track: Sequence[tuple[float, float, float]], colour: RGB,
           thickness: int) -> None:
    if len(track) < 2:
        return
    pts = np.array([lay.px(p[1:]) for p in track], np.int32)
    keep = np.concatenate([[True], np.any(pts[1:] != pts[:-1], axis=1)])
    cv2.polylines(img, [pts[keep]], False, colour, thickness, cv2.LINE_AA)


TICK_S = 10.0
"""Seconds between the time marks along a path."""


def _ticks(img: np.ndarray, lay: PathLayout, track: Sequence[tuple[float, float, float]], colour: RGB,
           taken: list[tuple[int, int]]) -> None:
    """A dot every TICK_S along the path, with its time; one too near another's is left out
    (the robot waiting in one place, the user's path crossing the robot's)."""
    if len(track) < 2:
        return
    times = [p[0] for p in track]
    dark = tuple(int(c * 0.6) for c in colour)
    for k in range(1, int(times[-1] // TICK_S) + 1):
        i = bisect.bisect_right(times, k * TICK_S) - 1
        if i < 0:
            continue
        x, y = lay.px(track[i][1:])
        if any(abs(x - a) < 30 and abs(y - b) < 16 for a, b in taken):
            continue
        taken.append((x, y))
        cv2.circle(img, (x, y), 4, (255, 255, 255), -1, cv2.LINE_AA)
        cv2.circle(img, (x, y), 4, dark, 1, cv2.LINE_AA)
        _text(img, f"{k * TICK_S:g}s", (x + 6, y - 6), dark, 0.4)


def _start(img: np.ndarray, at: tuple[int, int], colour: RGB) -> None:
    cv2.circle(img, at, 8, (255, 255, 255), -1, cv2.LINE_AA)
    cv2.circle(img, at, 8, colour, 3, cv2.LINE_AA)


def _end(img: np.ndarray, at: tuple[int, int], colour: RGB) -> None:
    x, y = at
    cv2.rectangle(img, (x - 7, y - 7), (x + 7, y + 7), colour, -1)
    cv2.rectangle(img, (x - 7, y - 7), (x + 7, y + 7), (30, 30, 30), 1)


def _legend(img: np.ndarray, lay: PathLayout) -> None:
    y = lay.height - lay.bottom // 2
    x = lay.margin
    for label, draw in (("the user's head", lambda x: cv2.line(img, (x, y), (x + 28, y), USER, 2, cv2.LINE_AA)),
                        ("the robot", lambda x: cv2.line(img, (x, y), (x + 28, y), ROBOT, 3, cv2.LINE_AA)),
                        ("pointing: hand to hit", lambda x: (cv2.line(img, (x, y), (x + 28, y), RAY, 2, cv2.LINE_AA),
                                                             cv2.circle(img, (x + 28, y), 5, RAY, -1, cv2.LINE_AA))),
                        ("start", lambda x: _start(img, (x + 14, y), (90, 90, 90))),
                        ("end", lambda x: _end(img, (x + 14, y), (90, 90, 90)))):
        draw(x)
        _text(img, label, (x + 38, y + 5), (40, 40, 40), 0.45)
        x += 38 + cv2.getTextSize(label, FONT, 0.45, 1)[0][0] + 28


# ---------------------------------------------------------------------------- a session's plots

class PlotRecorder:
    """What a session's plots need, gathered as it runs: the events (``on_event``), the
    user's frames and the robot's path (the Sim seen through :meth:`watch`). It changes no
    call and no event; :meth:`write` draws both plots.

        rec = PlotRecorder()
        house.replay(path, on_event=rec.on_event, sim=rec.watch(house.sim))
        rec.write(Path("out"), "breakfast")
    """

    MOVED = 0.01
    """How far the user's head or the robot moves before the next sample is kept, metres."""

    def __init__(self) -> None:
        self.events: list[Event] = []
        self.poses: list[PoseRecord] = []
        self.robot: list[tuple[float, float, float]] = []
        self.scene: Scene | None = None
        self.user = ""
        self._sim: Sim | None = None
        self._last: PoseRecord | None = None
        self._finished = False

    def watch(self, sim: Sim) -> Sim:
        """``sim`` seen through a proxy that shows this recorder every frame."""
        self._sim, self.scene = sim, sim.scene
        return cast("Sim", Watched(sim, before=self._frame))

    def on_event(self, e: Event) -> None:
        """One event of the stream, kept for the timeline (world facts are not plotted)."""
        if e.source == Source.WORLD:
            return
        self.events.append(e)
        if e.source == Source.PERCEPTION and e.cd is not None and e.cd.primitive == "ATTEND" \
                and self._last is not None and (not self.poses or self.poses[-1] is not self._last):
            self.poses.append(self._last)  # the hand as it pointed, however little it moved

    def _frame(self, t: float, user: UserPose | None) -> None:
        """Before each frame: the robot where the frame before left it; the user's new pose."""
        assert self._sim is not None
        self.user = self._sim.user or self.user
        p = self._sim.robot_pose.p
        _keep(self.robot, (t, float(p[0]), float(p[1])), self.MOVED)
        if user is not None:
            head, hands = user
            self._last = PoseRecord(t, head, dict(hands), {})
            if not self.poses or math.dist(self.poses[-1].head.p[:2], head.p[:2]) >= self.MOVED:
                self.poses.append(self._last)

    def finish(self) -> None:
        """The session has ended: the robot's and the user's last places join their paths
        (once; :meth:`write` calls it)."""
        if self._finished:
            return
        self._finished = True
        if self._sim is not None:
            p = self._sim.robot_pose.p
            end = max([0.0, *(e.t for e in self.events), self._sim.t])
            self.robot.append((end, float(p[0]), float(p[1])))
        if self._last is not None and (not self.poses or self.poses[-1] is not self._last):
            self.poses.append(self._last)

    def write(self, out_dir: Path, stem: str = "session", title: str = "") -> tuple[Path, Path]:
        """Both plots into ``out_dir``: ``STEM-timeline.png`` and ``STEM-paths.png``."""
        if self.scene is None:
            raise ValueError("the recorder watched no simulation (call watch first)")
        self.finish()
        title = title or f"{stem}, {self.user or 'nobody'} in the {self.scene.name} scene"
        marks = [(self._last.t, "the user's last frame")] if self._last is not None else []
        return (timeline(self.events, out_dir / f"{stem}-timeline.png", f"{title}: the event stream", marks=marks),
                paths(self.scene, self.poses, self.events, out_dir / f"{stem}-paths.png", self.robot,
                      f"{title}: seen from above"))


def _keep(track: list[tuple[float, float, float]], sample: tuple[float, float, float], moved: float) -> None:
    if not track or math.dist(track[-1][1:], sample[1:]) >= moved:
        track.append(sample)


def plot_replay(house: House, trajectory: str | Path, out_dir: Path, stem: str | None = None,
                on_event: Callable[[Event], None] | None = None) -> tuple[Path, Path]:
    """Replay ``trajectory`` in ``house`` (the robot acting as in ``virbot replay``) and write
    its timeline and path plots into ``out_dir``; the events go to ``on_event`` too."""
    rec = PlotRecorder()

    def heard(e: Event) -> None:
        rec.on_event(e)
        if on_event:
            on_event(e)

    house.replay(trajectory, on_event=heard, keep_events=False, sim=rec.watch(house.sim))
    return rec.write(out_dir, stem or Path(str(trajectory)).stem)


# ---------------------------------------------------------------------------- a benchmark's figures

MET: RGB = (55, 150, 75)
"""A bar whose goal is met."""
MISSED: RGB = (210, 55, 45)
"""A bar whose goal is missed."""
PLAIN: RGB = (85, 120, 175)
"""A bar with no goal."""
GOAL: RGB = (25, 25, 30)
"""The goal's tick across its bar's row."""


@dataclass(frozen=True)
class Bar:
    """One figure of a benchmark's table: a labelled value in its unit, perhaps with a goal."""

    label: str
    value: float
    """In ``unit``: a percentage from 0 to 100, milliseconds, commands a second..."""
    unit: str = ""
    """What the value counts, as printed after it: "%", " ms", "x", " /s"."""
    goal: float | None = None
    """The goal, in ``unit`` (None: the figure has none)."""
    at_most: bool = False
    """The goal is a ceiling (met when the value is at most the goal); else a floor."""
    text: str = ""
    """The value as the table prints it (default: the value, rounded, and its unit)."""
    ok: bool | None = None
    """Whether the table counts the goal met, where more than this value decides it (an exit
    status, say); None: the value against the goal decides."""

    @property
    def met(self) -> bool | None:
        """Whether the goal is met; None without one."""
        if self.goal is None:
            return None
        if self.ok is not None:
            return self.ok
        return self.value <= self.goal if self.at_most else self.value >= self.goal

    @property
    def shown(self) -> str:
        return self.text or f"{_number(self.value)}{self.unit}"


@dataclass(frozen=True)
class FigureGroup:
    """A titled block of bars on one axis of its own: one table of a benchmark (a split, an
    arena, a level)."""

    title: str
    bars: Sequence[Bar]
    """Top to bottom (kept as a tuple, whatever sequence is given)."""
    log: bool = False
    """A log axis, for timings over orders of magnitude (values at or under 0 sit at its start)."""
    limit: float | None = None
    """Where the axis ends (default: 100 when every bar is a percentage, else just past the
    largest value and goal); a longer bar stops there, its words still saying its value."""
    unit: str = ""
    """The axis's name (default: the bars' unit when they share one)."""

    def __post_init__(self) -> None:
        object.__setattr__(self, "bars", tuple(self.bars))


FIG_PAD, FIG_GAP, FIG_ROW, FIG_HEAD, FIG_AXIS = 20, 28, 24, 26, 38
"""The figures' margins, the gap between two groups, a bar's row, a group's title and its axis
(pixels)."""
LABEL, VALUE, TICK, NOTE = 0.45, 0.45, 0.38, 0.38
"""Font scales: bar labels, values, tick labels, goals and notes."""


def figures(title: str, groups: Sequence[FigureGroup], out: Path, columns: int = 1, width: int = 1000,
            subtitle: str = "") -> Path:
    """Write a benchmark's figures as horizontal bars to ``out`` (its folder made): each group
    a titled block on its own axis, ``columns`` groups side by side (dev and test, say), each
    bar its label, its value written at its end, and its goal (if any) as a tick across its
    row, the bar green where the goal is met and red where it is missed. The same figures give
    the same PNG bytes."""
    columns = max(1, min(columns, len(groups) or 1))
    cell = (width - 2 * FIG_PAD - (columns - 1) * FIG_GAP) // columns
    rows = [groups[i:i + columns] for i in range(0, len(groups), columns)]
    heights = [max(_group_height(g) for g in row) for row in rows]
    top = 44 + (20 if subtitle else 0)
    goals = any(b.goal is not None for g in groups for b in g.bars)
    legend = 34 if goals else 0
    height = top + sum(heights) + FIG_GAP * max(0, len(rows) - 1) + legend + FIG_PAD
    img = np.full((height, width, 3), BACKGROUND, np.uint8)
    _text(img, _clip(title, width - 2 * FIG_PAD, 0.6), (FIG_PAD, 28), (20, 20, 20), 0.6)
    if subtitle:
        _text(img, _clip(subtitle, width - 2 * FIG_PAD, NOTE + 0.04), (FIG_PAD, 50), (90, 90, 100), NOTE + 0.04)
    labels = [max(_label_width(g, cell) for g in groups[k::columns]) for k in range(columns)]  # one axis start a column
    y = top
    for row, h in zip(rows, heights):
        for k, group in enumerate(row):
            _group(img, group, FIG_PAD + k * (cell + FIG_GAP), y, cell, labels[k])
        y += h + FIG_GAP
    if goals:
        _figures_legend(img, height - FIG_PAD - 12, {b.met for g in groups for b in g.bars})
    save_png(img, out)
    return out


def _group_height(group: FigureGroup) -> int:
    return FIG_HEAD + FIG_ROW * max(1, len(group.bars)) + FIG_AXIS


@dataclass(frozen=True)
class _Scale:
    """A group's axis: values ``lo`` to ``hi`` over pixel columns ``x0`` to ``x1``."""

    lo: float
    hi: float
    log: bool
    x0: int
    x1: int

    def x(self, v: float) -> int:
        if self.log:
            v = max(v, self.lo)
            f = (math.log10(v) - math.log10(self.lo)) / (math.log10(self.hi) - math.log10(self.lo))
        else:
            f = (v - self.lo) / (self.hi - self.lo)
        return round(self.x0 + (self.x1 - self.x0) * min(max(f, 0.0), 1.0))

    def ticks(self) -> list[tuple[float, bool]]:
        """(value, labelled) of each grid line."""
        if self.log:
            a, b = round(math.log10(self.lo)), round(math.log10(self.hi))
            every = 1 if b - a <= 7 else 2
            out = [(10.0 ** e, (e - a) % every == 0) for e in range(a, b + 1)]
            minor = [(m * 10.0 ** e, False) for e in range(a, b) for m in (2, 5)] if b - a <= 4 else []
            return sorted(out + minor)
        widest = max(_width(_number(v), TICK) for v in (self.lo, self.hi))
        step = _step(self.hi - self.lo, max(1, min(6, (self.x1 - self.x0) // (widest + 14))))
        first = math.ceil(self.lo / step - 1e-9)
        return [(k * step, True) for k in range(first, math.floor(self.hi / step + 1e-9) + 1)]


def _step(span: float, parts: int = 6) -> float:
    """A round step that cuts ``span`` into at most ``parts`` parts."""
    base = 10.0 ** math.floor(math.log10(span / parts)) if span > 0 else 1.0
    return next(m * base for m in (1, 2, 2.5, 5, 10) if span / (m * base) <= parts)


def _scale(group: FigureGroup, x0: int, x1: int) -> _Scale:
    values = [b.value for b in group.bars if math.isfinite(b.value)] + \
        [b.goal for b in group.bars if b.goal is not None and math.isfinite(b.goal)]
    if group.log:
        pos = [v for v in values if v > 0] or [1.0]
        lo = 10.0 ** math.floor(math.log10(min(pos)) - 0.2)  # the smallest bar has some length
        hi = group.limit or 10.0 ** math.ceil(math.log10(max(pos)) + 1e-9)
        return _Scale(lo, max(hi, lo * 10), True, x0, x1)
    lo = min([0.0, *values])
    if group.limit is not None:
        hi = group.limit
    elif group.bars and all(b.unit.strip() == "%" for b in group.bars) and max(values, default=0) <= 100:
        hi = 100.0
    else:
        top = max([0.0, *values])
        hi = top * 1.04 if top > 0 else 1.0
        step = _step(hi - lo)
        hi = math.ceil(hi / step - 1e-9) * step
    if lo < 0:
        lo = math.floor(lo / _step(hi - lo)) * _step(hi - lo)
    return _Scale(lo, hi if hi > lo else lo + 1.0, False, x0, x1)


def _label_width(group: FigureGroup, width: int) -> int:
    """The pixels a group's labels take in a cell ``width`` wide (a longer label is cut)."""
    return min(max([_width(b.label, LABEL) for b in group.bars] + [40]) + 10, int(width * 0.38))


def _group(img: np.ndarray, group: FigureGroup, left: int, top: int, width: int, label_w: int) -> None:
    """One group in the cell from ``left`` ``width`` pixels wide, its labels ``label_w``: its
    title, its labels, its bars and values, its axis."""
    ink = (40, 40, 40)
    _text(img, _clip(group.title, width, 0.5), (left, top + 17), (20, 20, 20), 0.5)
    bars = group.bars
    if not bars:
        _text(img, "(no figures)", (left, top + FIG_HEAD + 16), (120, 120, 120), LABEL)
        return
    value_w = min(max([_width(_value_words(b), VALUE) for b in bars] + [40]) + 10, int(width * 0.3))
    scale = _scale(group, left + label_w, left + width - value_w)
    y0 = top + FIG_HEAD
    y1 = y0 + FIG_ROW * len(bars)
    for i in range(len(bars)):
        if i % 2:
            img[y0 + i * FIG_ROW:y0 + (i + 1) * FIG_ROW, left:left + width] = SHADE
    for v, labelled in scale.ticks():
        x = scale.x(v)
        cv2.line(img, (x, y0), (x, y1), GRID if labelled else (236, 236, 240), 1)
        cv2.line(img, (x, y1), (x, y1 + (5 if labelled else 3)), (90, 90, 90), 1)
        if labelled:
            words = _number(v)
            w = _width(words, TICK)
            _text(img, words, (min(max(x - w // 2, left), left + width - w), y1 + 18), ink, TICK)
    cv2.line(img, (scale.x0, y1), (scale.x1, y1), (60, 60, 60), 1)
    unit = group.unit or (bars[0].unit.strip() if len({b.unit.strip() for b in bars}) == 1 else "")
    if scale.log:
        unit = f"{unit}, log axis" if unit else "log axis"
    if unit:
        _text(img, unit, (scale.x1 - _width(unit, NOTE), y1 + 33), (100, 100, 110), NOTE)
    base = scale.x(max(scale.lo, 0.0)) if not scale.log else scale.x0
    for i, b in enumerate(bars):
        y = y0 + i * FIG_ROW
        _text(img, _clip(b.label, label_w - 10, LABEL), (left, y + 16), ink, LABEL)
        met = b.met
        colour = PLAIN if met is None else MET if met else MISSED
        end = scale.x(b.value) if math.isfinite(b.value) else base
        if end != base:
            cv2.rectangle(img, (min(base, end), y + 5), (max(base, end) - (end > base), y + FIG_ROW - 6), colour, -1)
        else:
            cv2.line(img, (base, y + 5), (base, y + FIG_ROW - 6), colour, 2)
        x = max(base, end) + 6
        if b.goal is not None:  # the words after the bar, or after the goal's tick where they would cross it
            g = scale.x(b.goal)
            cv2.line(img, (g, y + 1), (g, y + FIG_ROW - 2), GOAL, 2)
            if x - 8 <= g < x + _width(_value_words(b), VALUE) + 4:
                x = max(x, g + 7)
        dark = tuple(int(c * 0.6) for c in colour)
        shown = _width(b.shown, VALUE)
        if x + shown > left + width:  # no room after the bar: over its end, on the row's ground
            x = left + width - shown
            cv2.rectangle(img, (x - 3, y + 3), (left + width, y + FIG_ROW - 4), SHADE if i % 2 else BACKGROUND, -1)
        _text(img, b.shown, (x, y + 16), dark if met is not None else ink, VALUE)
        if b.goal is not None and x + shown + 6 + _width(_goal_words(b), NOTE) <= left + width:
            _text(img, _goal_words(b), (x + shown + 6, y + 16), (110, 110, 120), NOTE)


def _value_words(b: Bar) -> str:
    """What the widest row of a bar's words holds: its value and its goal."""
    return f"{b.shown}  {_goal_words(b)}" if b.goal is not None else b.shown


def _goal_words(b: Bar) -> str:
    assert b.goal is not None
    unit = b.unit if len(b.unit.strip()) <= 2 else ""  # "%", " ms" stay; a longer unit is the value's already
    return f"goal {'<=' if b.at_most else '>='} {_number(b.goal)}{unit}"


def _number(v: float) -> str:
    """A value as a label: whole numbers with thousands commas, else 3 significant digits."""
    if not math.isfinite(v):
        return str(v)
    if v == int(v) and abs(v) < 1e9:
        return f"{int(v):,}"
    if abs(v) >= 100:
        return f"{v:,.0f}"
    return f"{v:.3g}" if abs(v) >= 0.01 else f"{v:.2g}"


def _width(text: str, scale: float) -> int:
    return cv2.getTextSize(_ascii(text), FONT, scale, 1)[0][0]


def _clip(text: str, width: int, scale: float) -> str:
    """The words, or as much of them as ``width`` pixels hold, ending in '..'."""
    if _width(text, scale) <= width:
        return text
    for n in range(len(text) - 1, 0, -1):
        cut = text[:n].rstrip() + ".."
        if _width(cut, scale) <= width:
            return cut
    return ""


def _figures_legend(img: np.ndarray, y: int, shown: set[bool | None]) -> None:
    """The key to the bars' colours that are drawn (met, missed, no goal), and to the goal's tick."""
    x = FIG_PAD
    keys: list[tuple[str, RGB | None]] = [(words, colour) for words, colour, met in (
        ("goal met", MET, True), ("goal missed", MISSED, False), ("no goal", PLAIN, None)) if met in shown]
    keys.append(("the goal", None))
    for words, colour in keys:
        if colour is None:
            cv2.line(img, (x + 6, y - 8), (x + 6, y + 8), GOAL, 2)
        else:
            cv2.rectangle(img, (x, y - 6), (x + 22, y + 6), colour, -1)
        _text(img, words, (x + 30, y + 5), (40, 40, 40), LABEL)
        x += 30 + _width(words, LABEL) + 28
