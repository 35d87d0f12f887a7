"""The meshcat viewer: the house, the user and the robot in a browser, live or as a static page.

The only module that imports meshcat. It draws the :class:`~virbot_vr.house.scene.Scene` under name
paths the way meshcat-python does (``vis["house/kitchen/fridge"]``), then replays a session
(:func:`~virbot_vr.app.session.run_session`) and, in step with the simulation, moves what moves:
the user's head and hands (from the trajectory), the objects, the doors (``door_angles()``
through ``Placed.door_pose``) and the robot (all read from the :class:`~virbot_vr.house.sim.Sim`).
The event stream drives the overlays: the pointing ray and its hit (ATTEND percepts), the
robot's planned path (planner events with ``data["path"]``), the object the robot holds, a
caption panel fixed to the camera (what was heard, the CD understood, the script step, what
the robot does and says) and the robot's face: attentive while the user speaks, content when
a command is understood, puzzled when it asks again. The face is drawn in the viewer only;
the SAPIEN snapshots do not show it (``sim.py`` builds the robot).

Two ways out, one recorder: :func:`record_page` writes a self-contained HTML page holding a
meshcat Animation of the whole session (keyframes at :data:`FPS`, a timeline to scrub), with
no server; :func:`serve` starts meshcat's server bound to 127.0.0.1 only, plays the session
live at the speed of the simulation clock, then leaves the recording on the page.
"""

from __future__ import annotations

import argparse
import base64
import bisect
import contextlib
import ctypes
import io
import math
import os
import signal
import subprocess
import sys
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np
import umsgpack
from PIL import Image, ImageDraw, ImageFont

with warnings.catch_warnings():  # meshcat's server module imports zmq.eventloop.ioloop (deprecated)
    warnings.simplefilter("ignore", DeprecationWarning)
    import meshcat
    import meshcat.geometry as g
    import meshcat.transformations as tf
    from meshcat.animation import Animation
    from meshcat.commands import SetAnimation
    from meshcat.servers.tree import SceneTree, find_node, walk

from ..core.errors import VirbotError
from ..core.events import Event
from ..body.face import EXPRESSIONS, FACE_HOLD_S, expression_after
from ..core.geometry import Pose, quat_look, yaw_quat
from ..house.model import Part
from ..house.scene import Scene
from ..house.trajectory import HANDS, PoseRecord, open_trajectory

FPS = 12.0
"""Keyframes a second in the recording (and updates a second live)."""
RAY_S = 3.0
"""How long a pointing ray stays drawn after its ATTEND, seconds."""
SAYS_S = 5.0
"""How long the caption keeps what the robot said, seconds."""
CAMERA = "/Cameras/default/rotated/<object>"
"""meshcat's camera node; things under it stay fixed on the screen (the caption panel)."""
HELD_RADIUS = 0.2
"""The halo round what the robot holds, metres (meshcat's animation keys no scale)."""
HUD_DISTANCE = 0.2
"""How far in front of the camera the caption panel floats, metres (near plane 0.01)."""


# ---------------------------------------------------------------------------- the face

@lru_cache(maxsize=None)
def face_png(expression: str, width: int = 160, height: int = 120) -> bytes:
    """The robot's face as a PNG: a dark screen with light eyes and mouth."""
    s = 4  # draw large, shrink: smooth edges
    w, h = width * s, height * s
    img = Image.new("RGBA", (w, h), (0, 0, 0, 0))
    d = ImageDraw.Draw(img)
    d.rounded_rectangle((0, 0, w - 1, h - 1), radius=18 * s, fill=(22, 30, 46, 255), outline=(90, 100, 120, 255),
                        width=3 * s)
    ink = {"neutral": (150, 220, 255), "attentive": (120, 255, 200), "content": (255, 220, 110),
           "puzzled": (255, 150, 120)}[expression]
    lw = 7 * s
    ex, ey, er = (0.3 * w, 0.7 * w), 0.4 * h, 0.11 * h
    if expression == "content":
        for x in ex:  # happy closed eyes: arcs bent up
            d.arc((x - er * 1.3, ey - er, x + er * 1.3, ey + er * 1.4), 200, 340, fill=ink, width=lw)
        d.arc((0.3 * w, 0.45 * h, 0.7 * w, 0.82 * h), 20, 160, fill=ink, width=lw)
    elif expression == "attentive":
        for x in ex:  # wide open eyes, brows up
            d.ellipse((x - er * 1.25, ey - er * 1.25, x + er * 1.25, ey + er * 1.25), fill=ink)
            d.ellipse((x - er * 0.45, ey - er * 0.45, x + er * 0.45, ey + er * 0.45), fill=(22, 30, 46))
            d.line((x - er * 1.3, ey - er * 2.2, x + er * 1.3, ey - er * 2.4), fill=ink, width=lw // 2)
        d.ellipse((0.45 * w, 0.68 * h, 0.55 * w, 0.82 * h), outline=ink, width=lw // 2)
    elif expression == "puzzled":
        d.ellipse((ex[0] - er, ey - er, ex[0] + er, ey + er), fill=ink)
        d.ellipse((ex[1] - er * 0.7, ey - er * 0.5, ex[1] + er * 0.7, ey + er * 0.5), fill=ink)
        d.line((ex[0] - er * 1.4, ey - er * 2.6, ex[0] + er * 1.4, ey - er * 1.8), fill=ink, width=lw // 2)
        d.line((ex[1] - er * 1.4, ey - er * 1.4, ex[1] + er * 1.4, ey - er * 1.6), fill=ink, width=lw // 2)
        pts = [(0.32 * w + i * 0.04 * w, 0.74 * h + (0.035 * h if i % 2 else -0.035 * h)) for i in range(10)]
        d.line(pts, fill=ink, width=lw // 2, joint="curve")
        font = _font(int(0.3 * h))
        d.text((0.86 * w, 0.2 * h), "?", fill=ink, font=font, anchor="mm")
    else:
        for x in ex:
            d.ellipse((x - er, ey - er, x + er, ey + er), fill=ink)
        d.line((0.38 * w, 0.72 * h, 0.62 * w, 0.72 * h), fill=ink, width=lw // 2)
    return _png(img.resize((width, height), Image.LANCZOS))


@lru_cache(maxsize=None)
def _font(size: int) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    for name in ("DejaVuSansMono.ttf", "/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf"):
        with contextlib.suppress(OSError):
            return ImageFont.truetype(name, size)
    return ImageFont.load_default(size)


def _png(img: Image.Image) -> bytes:
    buf = io.BytesIO()
    img.save(buf, "PNG", optimize=True)
    return buf.getvalue()


# ---------------------------------------------------------------------------- the caption

@dataclass(frozen=True)
class Caption:
    """What the caption panel says at one moment."""

    heard: str = ""
    understood: str = ""
    script: str = ""
    doing: str = ""
    says: str = ""
    face: str = "neutral"

    def lines(self) -> list[tuple[str, str]]:
        return [("heard", self.heard), ("CD", self.understood), ("script", self.script),
                ("robot", self.doing), ("says", self.says)]


PANEL_PX = (1024, 176)


@lru_cache(maxsize=512)
def caption_png(caption: Caption) -> bytes:
    """The caption panel as a PNG: the face on the left, five labelled lines."""
    w, h = PANEL_PX
    img = Image.new("RGBA", (w, h), (16, 20, 28, 205))
    d = ImageDraw.Draw(img)
    face = Image.open(io.BytesIO(face_png(caption.face, 120, 90)))
    img.alpha_composite(face, (14, 22))
    small, font = _font(15), _font(18)
    d.text((74, 128), caption.face, fill=(200, 205, 215), font=small, anchor="ma")
    x0, label_w = 150, 70
    room = (w - x0 - label_w - 12)
    for i, (label, text) in enumerate(caption.lines()):
        y = 12 + i * 31
        d.text((x0, y), label, fill=(140, 170, 210), font=small)
        d.text((x0 + label_w, y - 2), _fit(d, text or "-", font, room), fill=(240, 240, 235) if text else (110, 115, 125),
               font=font)
    return _png(img.quantize(colors=64, method=Image.FASTOCTREE))


def _fit(d: ImageDraw.ImageDraw, text: str, font: Any, room: float) -> str:
    if d.textlength(text, font=font) <= room:
        return text
    while text and d.textlength(text + "…", font=font) > room:
        text = text[:-1]
    return text + "…"


@lru_cache(maxsize=None)
def label_png(text: str) -> bytes:
    """A room name to lie on its floor."""
    font = _font(44)
    probe = ImageDraw.Draw(Image.new("L", (1, 1)))
    tw = int(probe.textlength(text, font=font)) + 24
    img = Image.new("RGBA", (tw, 64), (0, 0, 0, 0))
    ImageDraw.Draw(img).text((tw / 2, 32), text, fill=(255, 255, 250, 255), font=font, anchor="mm",
                              stroke_width=3, stroke_fill=(40, 45, 60, 255))
    return _png(img)


# ---------------------------------------------------------------------------- meshcat bits

class _Plane(g.Geometry):
    """three.js PlaneGeometry (meshcat-python has none): width along x, height along y."""

    def __init__(self, width: float, height: float) -> None:
        super().__init__()
        self.width, self.height = width, height

    def lower(self, object_data: Any) -> dict[str, Any]:
        return {"uuid": self.uuid, "type": "PlaneGeometry", "width": self.width, "height": self.height}


def _hex(rgb: Sequence[float]) -> int:
    r, gr, b = (max(0, min(255, int(round(c * 255)))) for c in rgb)
    return (r << 16) | (gr << 8) | b


def _material(rgb: Sequence[float], opacity: float = 1.0) -> g.Material:
    return g.MeshLambertMaterial(color=_hex(rgb), opacity=opacity)


def _picture(png: bytes, **props: Any) -> g.Material:
    return g.MeshBasicMaterial(map=g.ImageTexture(g.PngImage(png)), transparent=True, **props)


def _matrix(pose: Pose) -> np.ndarray:
    m = tf.quaternion_matrix(pose.q)
    m[:3, 3] = pose.p
    return m


def _part_geometry(part: Part) -> tuple[g.Geometry, np.ndarray]:
    """A part's meshcat geometry and its transform in the body frame (cylinders stand on z)."""
    m = tf.translation_matrix(part.centre)
    if part.shape == "cylinder":
        r = part.size[0] / 2
        cyl = g.Cylinder(part.size[2], r)
        cyl.radialSegments = 24
        return cyl, m @ tf.rotation_matrix(math.pi / 2, (1, 0, 0))
    return g.Box(list(part.size)), m


def _segment(a: Sequence[float], b: Sequence[float], width: float, height: float) -> tuple[g.Geometry, np.ndarray]:
    """A flat bar from ``a`` to ``b`` (a ribbon on the floor, a ray in the air)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    v = b - a
    length = float(np.linalg.norm(v))
    m = _matrix(Pose.of((a + b) / 2, quat_look(v if length > 1e-9 else (1, 0, 0))))
    return g.Box([max(length, 1e-3), width, height]), m


Piece = tuple[Part, np.ndarray]
"""A part and the transform from its frame to the mesh's."""


def _merged(pieces: Sequence[Piece], lit: bool = True) -> tuple[g.Geometry, g.Material]:
    """Many coloured parts as one mesh with vertex colours: one draw call instead of one a
    part. ``lit=False``: flat colours that stand out (overlays)."""
    import trimesh

    verts, cols = [], []
    for part, m in pieces:
        if part.shape == "cylinder":
            mesh = trimesh.creation.cylinder(radius=part.size[0] / 2, height=part.size[2], sections=20)
        else:
            mesh = trimesh.creation.box(extents=part.size)
        mesh.apply_transform(m @ tf.translation_matrix(part.centre))
        tri = mesh.vertices[mesh.faces].reshape(-1, 3)  # unshared corners: flat shading
        verts.append(tri)
        cols.append(np.tile(np.asarray(part.colour, float), (len(tri), 1)))
    v = np.vstack(verts)
    return (g.TriangularMeshGeometry(v, np.arange(len(v)).reshape(-1, 3), np.vstack(cols)),
            (g.MeshLambertMaterial if lit else g.MeshBasicMaterial)(color=0xFFFFFF, vertexColors=True))


class _PageWindow:
    """Stands in for meshcat's ViewerWindow with no server: keeps the scene tree the way
    meshcat's server does and writes the same self-contained page from it."""

    def __init__(self) -> None:
        self.tree = SceneTree()
        self.web_url = ""

    def send(self, command: Any) -> None:
        data = command.lower()
        kind = data["type"]
        path = [p for p in data["path"].split("/") if p]
        packed = umsgpack.packb(data)
        node = find_node(self.tree, path)
        if kind == "set_transform":
            node.transform = packed
        elif kind == "set_object":
            node.object = packed
            node.properties = []
        elif kind == "set_property":
            node.properties = [p for p in node.properties if umsgpack.unpackb(p)["property"] != data["property"]]
            node.properties.append(packed)
        elif kind == "set_animation":
            node.animation = packed
        elif kind == "delete" and path:
            find_node(self.tree, path[:-1]).pop(path[-1], None)

    def get_scene(self) -> str:
        """The page: meshcat's viewer script and every command, decoded in one go (meshcat's
        own page fetches each command from a data URL, which takes seconds for a house)."""
        blobs = []
        for node in walk(self.tree):
            for blob in (node.object, *node.properties, node.transform, node.animation):
                if blob is not None:
                    blobs.append('"' + base64.b64encode(blob).decode("ascii") + '"')
        js = Path(meshcat.__file__).parent.joinpath("viewer", "dist", "main.min.js").read_text(encoding="utf-8")
        return _PAGE.format(js=js, commands=",\n".join(blobs))


_PAGE = """<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>virbot-vr: the house, the user and the robot</title>
<link rel="icon" href="data:,">
<style>body {{ margin: 0; }} #meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>{js}</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
var virbotCommands = [
{commands}
];
for (const text of virbotCommands) {{
  const raw = atob(text);
  const bytes = new Uint8Array(raw.length);
  for (let i = 0; i < raw.length; i++) bytes[i] = raw.charCodeAt(i);
  viewer.handle_command_bytearray(bytes);
}}
virbotCommands = null;
window.virbotLoaded = performance.now();
requestAnimationFrame(() => requestAnimationFrame(() => {{ window.virbotDrawn = performance.now(); }}));
</script>
</body>
</html>
"""


# ---------------------------------------------------------------------------- the stage

@dataclass
class _Track:
    value: Any
    seen: int
    """The last keyframe index this value was current at."""
    keyed: int | None = None
    """The last keyframe index written to the animation."""


class Stage:
    """What the recorder draws on: a Visualizer, and an Animation of everything that moves.

    ``live``: changes also go to the browser as they happen, paced by the simulation clock.
    """

    def __init__(self, vis: meshcat.Visualizer, fps: float = FPS, live: bool = False, speed: float = 1.0) -> None:
        self.vis = vis
        self.fps = fps
        self.live = live
        self.speed = speed
        self.anim = Animation(default_framerate=int(fps))
        self.tracks: dict[tuple[str, str], _Track] = {}
        self.frame = 0
        self.clock: float | None = None

    def add(self, path: str, geometry: g.Geometry, material: g.Material, matrix: np.ndarray | None = None,
            visible: bool = True) -> None:
        node = self.vis[path]
        node.set_object(geometry, material)
        if matrix is not None:
            node.set_transform(matrix)
        if not visible:
            node.set_property("visible", False)

    def place(self, path: str, matrix: np.ndarray) -> None:
        self.vis[path].set_transform(matrix)

    def start_track(self, path: str, what: str, value: Any) -> None:
        """Something that will change; ``what`` is "pose" (a 4x4 matrix) or "visible"."""
        self.tracks[(path, what)] = _Track(value, self.frame)

    def show(self, t: float, changes: dict[tuple[str, str], Any]) -> None:
        """The state at simulation time ``t``: the tracked values that hold now."""
        k = int(round(t * self.fps))
        if self.live:
            self._pace(t)
        for key, value in changes.items():
            tr = self.tracks.get(key)
            if tr is None:
                continue
            if _same(tr.value, value):
                tr.seen = k
                continue
            if tr.keyed != tr.seen:
                self._key(key, tr.seen, tr.value)
            self._key(key, k, value)
            tr.value, tr.seen, tr.keyed = value, k, k
            if self.live:
                path, what = key
                if what == "pose":
                    self.vis[path].set_transform(value)
                else:
                    self.vis[path].set_property("visible", bool(value))
        self.frame = k

    def _key(self, key: tuple[str, str], k: int, value: Any) -> None:
        path, what = key
        with self.anim.at_frame(self.vis, k) as frame:
            if what == "pose":
                frame[path].set_transform(value)
            else:
                frame[path].set_property("visible", "boolean", bool(value))

    def _pace(self, t: float) -> None:
        now = time.monotonic()
        if self.clock is None:
            self.clock = now - t / self.speed
        ahead = self.clock + t / self.speed - now
        if ahead > 0:
            time.sleep(ahead)

    def finish(self, play: bool) -> None:
        """Hand the recording to the page (the timeline under Animations)."""
        for key, tr in self.tracks.items():
            if tr.keyed is not None and tr.keyed != tr.seen:
                self._key(key, tr.seen, tr.value)
        if self.anim.clips:
            self.vis.window.send(_SetAnimation(self.anim, play=play, repetitions=1))


class _SetAnimation(SetAnimation):
    """meshcat's set_animation, kept at its last frame when it ends (meshcat-python cannot
    say so; without it three.js puts everything back where it was before the animation)."""

    def lower(self) -> dict[str, Any]:
        data = super().lower()
        data["options"]["clampWhenFinished"] = True
        return data


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return a.shape == b.shape and bool(np.allclose(a, b, atol=5e-4))
    return a == b


# ---------------------------------------------------------------------------- the house

def draw_house(stage: Stage, scene: Scene) -> None:
    """The static house, the place graph, the doors, objects, the user and the robot."""
    vis = stage.vis
    w, d = scene.size
    vis.set_transform(tf.translation_matrix((-w / 2, -d / 2, 0.0)))  # orbit about the middle
    vis["/Grid"].set_property("visible", False)
    vis["/Axes"].set_property("visible", False)
    vis["/Background"].set_property("top_color", [0.82, 0.87, 0.93])
    vis["/Background"].set_property("bottom_color", [0.55, 0.6, 0.68])
    stage.add("house/floor", g.Box([w + 1.0, d + 1.0, 0.1]), _material(np.multiply(scene.floor_colour, 0.8)),
              tf.translation_matrix((w / 2, d / 2, -0.06)))
    for i, room in enumerate(scene.rooms):
        x0, y0, x1, y1 = room.rect
        shade = 0.92 + 0.08 * (i % 3) / 2
        stage.add(f"house/{room.name}/floor", g.Box([x1 - x0, y1 - y0, 0.02]),
                  _material(np.clip(np.multiply(scene.floor_colour, shade), 0, 1)),
                  tf.translation_matrix(((x0 + x1) / 2, (y0 + y1) / 2, -0.01)))
        png = label_png(room.name)
        lw = 0.3 * Image.open(io.BytesIO(png)).width / 64
        # a sign on the west end of the room's south wall, leaning back towards the default view
        stage.add(f"house/{room.name}/label", _Plane(lw, 0.3), _picture(png),
                  tf.translation_matrix((x0 + 0.25 + lw / 2, y0 + 0.1, scene.wall_height + 0.18))
                  @ tf.rotation_matrix(math.radians(60), (1, 0, 0)))
    t = scene.wall_thickness
    walls: list[Piece] = []
    for wall in scene.walls:
        for x0, y0, x1, y1 in wall.pieces():
            size = (x1 - x0 + t, t, scene.wall_height) if y0 == y1 else (t, y1 - y0 + t, scene.wall_height)
            walls.append((Part("box", ((x0 + x1) / 2, (y0 + y1) / 2, scene.wall_height / 2), size,  # type: ignore[arg-type]
                               scene.wall_colour), np.eye(4)))
    stage.add("house/walls", *_merged(walls))
    for f in scene.furniture.values():
        base = f"house/{f.room}/{f.name}"
        stage.place(base, _matrix(f.pose))
        stage.add(f"{base}/body", *_merged([(part, np.eye(4)) for part in f.kind.parts]))
        if f.kind.door is not None:
            door = f"{base}/door"
            stage.add(f"{door}/body", *_merged([(part, np.eye(4)) for part in f.kind.door_parts()]))
            rest = _matrix(f.pose.inverse() * f.door_pose(0.0))
            stage.place(door, rest)
            stage.start_track(door, "pose", rest)
    _draw_places(stage, scene)
    for o in scene.objects.values():
        geom, m = _part_geometry(o.kind.parts[0])
        stage.add(f"objects/{o.name}/body", geom, _material(o.kind.parts[0].colour), m)
        stage.place(f"objects/{o.name}", _matrix(o.pose))
        stage.start_track(f"objects/{o.name}", "pose", _matrix(o.pose))
    _draw_user(stage, scene)
    _draw_robot(stage, scene)


def _draw_places(stage: Stage, scene: Scene) -> None:
    """The topological map on the floor: edges as thin blue bars, places as discs (doors orange)."""
    colour = (0.25, 0.45, 0.75)
    pieces: list[Piece] = []
    for a, b, _ in scene.edges:
        pa, pb = np.array((*scene.places[a].xy, 0.006)), np.array((*scene.places[b].xy, 0.006))
        length = float(np.linalg.norm(pb - pa))
        m = _matrix(Pose.of((pa + pb) / 2, quat_look(pb - pa)))
        pieces.append((Part("box", (0.0, 0.0, 0.0), (length, 0.025, 0.004), colour), m))
    for p in scene.places.values():
        r = 0.07 if p.stop else 0.1
        pieces.append((Part("cylinder", (*p.xy, 0.008), (2 * r, 2 * r, 0.006),  # type: ignore[arg-type]
                            (0.95, 0.6, 0.2) if p.door else colour), np.eye(4)))
    stage.add("house/places", *_merged(pieces))


def _draw_user(stage: Stage, scene: Scene) -> None:
    a = scene.avatar
    stage.add("user/head/skull", g.Sphere(a.head_radius), _material(a.skin_colour))
    stage.add("user/head/glasses", g.Box([0.06, 0.14, 0.04]), _material(a.glasses_colour),
              tf.translation_matrix((a.head_radius * 0.8, 0, 0.02)))
    for h in HANDS:
        stage.add(f"user/{h}/palm", g.Box(list(a.hand_size)), _material(a.skin_colour))
    cyl = g.Cylinder(a.body_size[1], a.body_size[0] / 2)
    cyl.radialSegments = 24
    stage.add("user/body/torso", cyl, _material(a.body_colour), tf.rotation_matrix(math.pi / 2, (1, 0, 0)))
    hidden = tf.translation_matrix((0, 0, -10))
    for part in ("head", "body", *HANDS):
        stage.place(f"user/{part}", hidden)
        stage.start_track(f"user/{part}", "pose", hidden)


FACE_AT = (0.134, 0.0, 1.22)
FACE_SIZE = (0.27, 0.2)


def _draw_robot(stage: Stage, scene: Scene) -> None:
    r = scene.robot
    body = [(part, np.eye(4)) for part in r.parts] + [(Part("box", r.hand, r.hand_size, r.hand_colour), np.eye(4))]
    stage.add("robot/body", *_merged(body))
    # the face looks along +x: the picture's x along +y, its y along +z
    turn = np.array([[0, 0, 1, 0], [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 0, 1]], float)
    for e in EXPRESSIONS:
        stage.add(f"robot/face/{e}", _Plane(*FACE_SIZE), _picture(face_png(e)),
                  tf.translation_matrix(FACE_AT) @ turn, visible=e == "neutral")
        stage.start_track(f"robot/face/{e}", "visible", e == "neutral")
    start = scene.start["robot"]
    xy = scene.places[start.at].xy
    m = _matrix(Pose.of((*xy, 0.0), yaw_quat(start.yaw)))
    stage.place("robot", m)
    stage.start_track("robot", "pose", m)
    stage.add("overlays/held", g.Sphere(HELD_RADIUS), _material((1.0, 0.85, 0.2), 0.4), visible=False)
    stage.start_track("overlays/held", "visible", False)
    stage.start_track("overlays/held", "pose", np.eye(4))


def aim_camera(stage: Stage, position: Sequence[float], scene: Scene) -> None:
    """Put meshcat's camera at a world point (it looks at the middle of the house)."""
    w, d = scene.size
    x, y, z = position[0] - w / 2, position[1] - d / 2, position[2]
    stage.vis[CAMERA].set_property("position", [x, z, -y])


# ---------------------------------------------------------------------------- the recorder

@dataclass
class _Overlay:
    path: str
    until: float
    """Simulation time it goes at, seconds."""


@dataclass
class _State:
    heard: str = ""
    understood: str = ""
    script: str = ""
    doing: str = ""
    says: str = ""
    says_until: float = 0.0
    face: str = "neutral"
    face_until: float = 0.0
    overlays: list[_Overlay] = field(default_factory=list)
    path: str = ""
    caption: Caption = field(default_factory=Caption)


class Recorder:
    """Reads the event stream and the simulation each frame; draws both on a :class:`Stage`."""

    def __init__(self, stage: Stage, scene: Scene, poses: Sequence[PoseRecord], user: str) -> None:
        self.stage = stage
        self.scene = scene
        self.poses = list(poses)
        self.times = [p.t for p in self.poses]
        self.user = user
        self.sim: Any = None
        self.next_t = 0.0
        self.state = _State()
        self.count = 0
        self.captions: dict[Caption, str] = {}
        self._caption(Caption())

    # -- events
    def on_event(self, e: Event) -> None:
        s = self.state
        face = expression_after(e)
        if face is not None:
            s.face, s.face_until = face, e.t + FACE_HOLD_S.get(face, 0.0)
        if e.source == "speech" and e.data.get("nbest"):
            s.heard = f'"{e.data["nbest"][0][0]}"'
        elif e.source == "language" and e.text.startswith("chose "):
            s.heard = e.text[len("chose "):]
        if e.cd is not None and e.source in ("perception", "language", "fusion"):
            s.understood = str(e.cd)
        if e.source == "script" and e.data.get("script"):
            step = e.data.get("step")
            s.script = f'{e.data["script"]} / {step} ({e.data.get("status", "")})' if step else \
                f'{e.data["script"]} {e.text.split()[1] if len(e.text.split()) > 1 else ""}'.strip()
        elif e.source == "script" and e.data.get("step"):
            s.script = f'{e.data["step"]} (due)'
        if e.source == "planner" and e.cd is not None:
            s.doing = str(e.cd) + ("  [goal]" if e.text == "goal" else "")
        elif e.source == "planner" and e.text.startswith("goal "):
            s.doing = e.text
            self._end_path(e.t)
        elif e.source == "robot":
            s.doing = f"did {e.text}" + ("" if e.data.get("ok", True) else " (failed)")
        if e.source == "say" or (e.cd is not None and e.cd.primitive == "SPEAK" and str(e.cd.get("ACTOR")) == "robot"):
            s.says, s.says_until = _quote(e), e.t + SAYS_S
        if e.source == "perception" and e.cd is not None and e.cd.primitive == "ATTEND" and "hit" in e.data:
            self._ray(e)
        if e.source == "planner" and isinstance(e.data.get("path"), list):
            self._planned(e.t, e.data["path"])

    def _ray(self, e: Event) -> None:
        hand = self._pose_at(e.t).hands[e.data.get("hand", "right")]
        hit = e.data["hit"]
        n = self._next()
        geom, m = _segment(hand.p, hit, 0.015, 0.015)
        self.stage.add(f"overlays/ray/{n}", geom, g.MeshBasicMaterial(color=0xE02020), m, visible=False)
        s = g.Sphere(0.07)
        self.stage.add(f"overlays/hit/{n}", s, g.MeshBasicMaterial(color=0xFF2020, opacity=0.75),
                       tf.translation_matrix(hit), visible=False)
        for kind in ("ray", "hit"):
            path = f"overlays/{kind}/{n}"
            self.stage.start_track(path, "visible", False)
            self.state.overlays.append(_Overlay(path, e.t + RAY_S))

    def _planned(self, t: float, places: Sequence[str]) -> None:
        self._end_path(t)
        pts = [self.scene.places[p].xy for p in places if p in self.scene.places]
        if len(pts) < 2:
            return
        n = self._next()
        base = f"overlays/path/{n}"
        colour = (1.0, 0.5, 0.05)
        pieces: list[Piece] = []
        for a, b in zip(pts, pts[1:]):
            pa, pb = np.array((*a, 0.02)), np.array((*b, 0.02))
            m = _matrix(Pose.of((pa + pb) / 2, quat_look(pb - pa)))
            pieces.append((Part("box", (0.0, 0.0, 0.0), (float(np.linalg.norm(pb - pa)), 0.11, 0.012), colour), m))
        pieces.append((Part("cylinder", (*pts[-1], 0.02), (0.32, 0.32, 0.012), colour), np.eye(4)))  # type: ignore[arg-type]
        self.stage.add(base, *_merged(pieces, lit=False), visible=False)
        self.stage.start_track(base, "visible", False)
        self.state.overlays.append(_Overlay(base, math.inf))
        self.state.path = base

    def _end_path(self, t: float) -> None:
        for o in self.state.overlays:
            if o.path == self.state.path:
                o.until = t
        self.state.path = ""

    def _next(self) -> int:
        self.count += 1
        return self.count

    def _pose_at(self, t: float) -> PoseRecord:
        i = bisect.bisect_right(self.times, t + 1e-9) - 1
        return self.poses[max(0, min(i, len(self.poses) - 1))]

    def _caption(self, c: Caption) -> str:
        if c not in self.captions:
            path = f"{CAMERA}/hud/caption-{len(self.captions)}"
            h = HUD_DISTANCE * 0.29
            wdt = h * PANEL_PX[0] / PANEL_PX[1]
            top = HUD_DISTANCE * math.tan(math.radians(37.5))
            self.stage.add(path, _Plane(wdt, h), _picture(caption_png(c), depthTest=False, depthWrite=False),
                           tf.translation_matrix((0.0, top - h / 2 - 0.004, -HUD_DISTANCE)),
                           visible=not self.captions)
            self.stage.start_track(path, "visible", not self.captions)
            self.captions[c] = path
        return self.captions[c]

    # -- frames
    def on_frame(self, t: float, last: bool = False) -> None:
        """Sample the simulation (at the stage's rate; ``last``: now, whatever the rate)."""
        if (t + 1e-9 < self.next_t and not last) or self.sim is None:
            return
        self.next_t = (math.floor(t * self.stage.fps + 1e-6) + 1) / self.stage.fps
        sim, scene, s = self.sim, self.scene, self.state
        changes: dict[tuple[str, str], Any] = {}
        pose = self._pose_at(t)
        changes[("user/head", "pose")] = _matrix(pose.head)
        for h in HANDS:
            changes[(f"user/{h}", "pose")] = _matrix(pose.hands[h])
        gaze = pose.head.axis(0)
        yaw = math.atan2(gaze[1], gaze[0])
        a = scene.avatar
        drop = a.head_radius + a.body_size[1] / 2 + 0.1
        back = (pose.head.p[0] - 0.08 * math.cos(yaw), pose.head.p[1] - 0.08 * math.sin(yaw), pose.head.p[2] - drop)
        changes[("user/body", "pose")] = _matrix(Pose.of(back, yaw_quat(yaw)))
        for name in scene.objects:
            changes[(f"objects/{name}", "pose")] = _matrix(sim.object_pose(name))
        angles = sim.door_angles()
        for name, f in scene.furniture.items():
            if f.kind.door is not None:
                changes[(f"house/{f.room}/{name}/door", "pose")] = _matrix(f.pose.inverse() * f.door_pose(angles[name]))
        changes[("robot", "pose")] = _matrix(sim.robot_pose)
        held = sim.robot_holds
        changes[("overlays/held", "visible")] = bool(held)
        if held:
            changes[("overlays/held", "pose")] = tf.translation_matrix(sim.object_pose(held).p)
        if s.face != "neutral" and t >= s.face_until:
            s.face = "neutral"
        for e in EXPRESSIONS:
            changes[(f"robot/face/{e}", "visible")] = e == s.face
        for o in s.overlays:
            changes[(o.path, "visible")] = t < o.until
        s.overlays = [o for o in s.overlays if t < o.until + 1.0]
        if s.says and t >= s.says_until:
            s.says = ""
        doing = " · ".join(x for x in (f"holding {held}" if held else "", s.doing) if x)
        caption = Caption(s.heard, s.understood, s.script, doing, s.says, s.face)
        if caption != s.caption:
            changes[(self._caption(s.caption), "visible")] = False
            changes[(self._caption(caption), "visible")] = True
            s.caption = caption
        if last:  # a keyframe of its own, after every other
            t = max(t, (self.stage.frame + 1) / self.stage.fps)
        self.stage.show(t, changes)


def _quote(e: Event) -> str:
    if e.text and e.source == "say":
        return f'"{e.text}"'
    said = e.cd.get("OBJECT") if e.cd is not None else ""
    return f'"{str(said).strip(chr(34))}"'


class _Watched:
    """The session's simulation, with each idle step (the robot working after the user's
    trajectory ended) reported to the recorder too."""

    def __init__(self, sim: Any, after: Callable[[float], None]) -> None:
        self._sim = sim
        self._after = after

    def __getattr__(self, name: str) -> Any:
        return getattr(self._sim, name)

    def idle(self, dt: float) -> None:
        self._sim.idle(dt)
        self._after(self._sim.t)


def play(stage: Stage, trajectory: str | Path, on_event: Callable[[Event], None] | None = None) -> Recorder:
    """Draw the house on ``stage`` and replay a session on it, frame by frame."""
    from ..app.replay import shared_sim
    from ..house.loader import load_scene
    from ..app.session import run_session

    with open_trajectory(trajectory) as reader:
        header = reader.header
        poses = [r for r in reader if isinstance(r, PoseRecord)]
    if not poses:
        raise VirbotError("the trajectory has no pose records", str(trajectory))
    scene = load_scene(header.scene)
    draw_house(stage, scene)
    aim_camera(stage, (scene.size[0] / 2, -1.5, 9.5), scene)
    rec = Recorder(stage, scene, poses, header.user)
    rec.sim = shared_sim(header.scene)

    def heard(e: Event) -> None:
        rec.on_event(e)
        if on_event:
            on_event(e)

    session = run_session(trajectory, on_event=heard, on_frame=rec.on_frame, sim=_Watched(rec.sim, rec.on_frame))
    rec.on_frame(session.end, last=True)  # the robot's last act (it put something down, say)
    return rec


# ---------------------------------------------------------------------------- the static page

def record_page(trajectory: str | Path, out: Path | None = None, fps: float = FPS) -> str:
    """The whole session as one self-contained HTML page (a meshcat Animation); written to
    ``out`` when given."""
    vis = meshcat.Visualizer(window=_PageWindow())
    stage = Stage(vis, fps)
    play(stage, trajectory)
    stage.finish(play=True)
    html = vis.static_html()
    if out is not None:
        Path(out).write_text(html, encoding="utf-8")
    return html


# ---------------------------------------------------------------------------- the live server

class PortTaken(VirbotError):
    pass


@dataclass
class Server:
    """meshcat's server in a child process, bound to 127.0.0.1; ``close()`` ends it."""

    proc: subprocess.Popen
    zmq_url: str
    web_url: str

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(3)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        if self.proc.stdout:
            self.proc.stdout.close()


def start_server(port: int | None = None) -> Server:
    """Start the server (web page on ``port``, or the first free one from 7000)."""
    args = [sys.executable, "-m", "virbot_vr.viewer.stage", "serve", "--parent", str(os.getpid())]
    if port is not None:
        args += ["--port", str(port)]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, stdin=subprocess.DEVNULL,
                            text=True)
    got: dict[str, str] = {}
    assert proc.stdout is not None
    while "web_url" not in got:
        line = proc.stdout.readline()
        if not line:
            break
        key, _, value = line.strip().partition("=")
        got[key] = value
    if "web_url" not in got:
        proc.wait()
        proc.stdout.close()
        if "taken" in got:
            raise PortTaken(f"port {got['taken']} on 127.0.0.1 is taken: choose another with --port")
        raise VirbotError(f"the meshcat server did not start: {got.get('error', 'no reason given')}")
    return Server(proc, got["zmq_url"], got["web_url"])


def serve(trajectory: str | Path, port: int | None = None, speed: float = 1.0,
          on_ready: Callable[[str], None] = print, wait_for_browser: bool = True) -> None:
    """``virbot view``: start the server, print the URL, play the session live (once a
    browser is there), keep the recording on the page, serve until Ctrl-C or SIGTERM."""
    server = start_server(port)
    old = signal.signal(signal.SIGTERM, _exit_on_sigterm)
    try:
        with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints its own "open the URL"
            vis = meshcat.Visualizer(zmq_url=server.zmq_url)
        on_ready(server.web_url)
        if wait_for_browser:
            print("waiting for a browser to open the page ...", flush=True)
            _wait_for_browser(vis.window)
        stage = Stage(vis, FPS, live=True, speed=speed)
        play(stage, trajectory, on_event=lambda e: print(e.line(), flush=True))
        stage.finish(play=False)
        print(f"replay done: the whole session is under Animations on the page; Ctrl-C to stop", flush=True)
        while server.proc.poll() is None:
            time.sleep(0.5)
    finally:
        server.close()
        signal.signal(signal.SIGTERM, old)


def _wait_for_browser(window: Any) -> None:
    """meshcat's ``ViewerWindow.wait``, in slices of 0.2 s. The kernel may hand Ctrl-C to any
    thread not blocking it (numpy's, SAPIEN's); there it only sets Python's flag, which a
    main thread blocked in zmq never looks at, and the viewer waited on (1 run in 3)."""
    window.zmq_socket.send(b"wait")
    while not window.zmq_socket.poll(200):
        pass
    window.zmq_socket.recv()


def _exit_on_sigterm(signum: int, frame: Any) -> None:
    raise SystemExit(128 + signum)


def _serve_child(port: int | None, parent: int) -> int:
    """The server process: meshcat's bridge, its web page bound to 127.0.0.1 only; it dies
    with its parent (PR_SET_PDEATHSIG), so a killed `virbot view` leaves no orphan."""
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    if os.getppid() != parent:
        return 1
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    class LocalBridge(ZMQWebSocketBridge):
        def make_app(self) -> Any:
            app = super().make_app()
            listen = app.listen
            app.listen = lambda p, **kw: listen(p, address="127.0.0.1", **kw)
            return app

    try:
        with contextlib.redirect_stdout(sys.stderr):
            bridge = LocalBridge(host="127.0.0.1", port=port)
    except OSError as e:
        print(f"taken={port}" if port is not None else f"error={e}", flush=True)
        return 2
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    with contextlib.suppress(KeyboardInterrupt):
        bridge.run()
    return 0


def _main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m virbot_vr.viewer.stage")
    sub = p.add_subparsers(dest="what", required=True)
    s = sub.add_parser("serve", help="(internal) the meshcat server process")
    s.add_argument("--port", type=int)
    s.add_argument("--parent", type=int, required=True)
    args = p.parse_args(argv)
    return _serve_child(args.port, args.parent)


if __name__ == "__main__":
    sys.exit(_main())
