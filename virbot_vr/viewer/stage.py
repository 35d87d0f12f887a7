"""The meshcat side of the viewer: the stage a session is drawn on, and the house drawn on it.

The only module that imports meshcat. It draws the :class:`~virbot_vr.house.scene.Scene` under name
paths the way meshcat-python does (``vis["house/kitchen/fridge"]``): the house, the place graph,
the doors, the objects, the user and the robot. A :class:`Stage` keys what moves into a meshcat
Animation (and, live, sends it to the browser as it happens); :func:`visualizer` gives either a
Visualizer on the live server or one on a self-contained page with no server
(:class:`_PageWindow`). The face is drawn in the viewer only; the SAPIEN snapshots do not show
it (``sim.py`` builds the robot).
"""

from __future__ import annotations

import base64
import io
import math
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import umsgpack
from PIL import Image

with warnings.catch_warnings():  # meshcat's server module imports zmq.eventloop.ioloop (deprecated)
    warnings.simplefilter("ignore", DeprecationWarning)
    import meshcat
    import meshcat.geometry as g
    import meshcat.transformations as tf
    from meshcat.animation import Animation
    from meshcat.commands import SetAnimation
    from meshcat.servers.tree import SceneTree, find_node, walk

from ..body.face import EXPRESSIONS
from ..core.geometry import Point, Pose, quat_look, yaw_quat
from ..house.model import Part
from ..house.scene import Scene
from ..house.trajectory import HANDS
from .pictures import face_png, label_png

FPS = 12.0
"""Keyframes a second in the recording (and updates a second live)."""
CAMERA = "/Cameras/default/rotated/<object>"
"""meshcat's camera node; things under it stay fixed on the screen (the caption panel)."""
HELD_RADIUS = 0.2
"""The halo round what the robot holds, metres (meshcat's animation keys no scale)."""


# ---------------------------------------------------------------------------- meshcat bits

class Plane(g.Geometry):
    """three.js PlaneGeometry (meshcat-python has none): width along x, height along y."""

    def __init__(self, width: float, height: float) -> None:
        super().__init__()
        self.width, self.height = width, height

    def lower(self, object_data: Any) -> dict[str, Any]:
        return {"uuid": self.uuid, "type": "PlaneGeometry", "width": self.width, "height": self.height}


def _hex(rgb: Point) -> int:
    r, gr, b = (max(0, min(255, int(round(c * 255)))) for c in rgb)
    return (r << 16) | (gr << 8) | b


def _material(rgb: Point, opacity: float = 1.0) -> g.Material:
    return g.MeshLambertMaterial(color=_hex(rgb), opacity=opacity)


def picture_material(png: bytes, **props: Any) -> g.Material:
    return g.MeshBasicMaterial(map=g.ImageTexture(g.PngImage(png)), transparent=True, **props)


def pose_matrix(pose: Pose) -> np.ndarray:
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


def segment(a: Point, b: Point, width: float, height: float) -> tuple[g.Geometry, np.ndarray]:
    """A flat bar from ``a`` to ``b`` (a ribbon on the floor, a ray in the air)."""
    pa, pb = np.asarray(a, float), np.asarray(b, float)
    v = pb - pa
    length = float(np.linalg.norm(v))
    m = pose_matrix(Pose.of((pa + pb) / 2, quat_look(v if length > 1e-9 else (1, 0, 0))))
    return g.Box([max(length, 1e-3), width, height]), m


Piece = tuple[Part, np.ndarray]
"""A part and the transform from its frame to the mesh's."""


def merged_mesh(pieces: Sequence[Piece], lit: bool = True) -> tuple[g.Geometry, g.Material]:
    """Many coloured parts as one mesh with vertex colours: one draw call instead of one a
    part. ``lit=False``: flat colours that stand out (overlays)."""
    import trimesh

    verts, cols = [], []
    for part, m in pieces:
        if part.shape == "cylinder":
            mesh = trimesh.creation.cylinder(radius=part.size[0] / 2, height=part.size[2], sections=20)
        elif part.shape == "sphere":
            mesh = trimesh.creation.icosphere(subdivisions=2, radius=part.size[0] / 2)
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
        stage.add(f"house/{room.name}/label", Plane(lw, 0.3), picture_material(png),
                  tf.translation_matrix((x0 + 0.25 + lw / 2, y0 + 0.1, scene.wall_height + 0.18))
                  @ tf.rotation_matrix(math.radians(60), (1, 0, 0)))
    t = scene.wall_thickness
    walls: list[Piece] = []
    for wall in scene.walls:
        for x0, y0, x1, y1 in wall.pieces():
            size = (x1 - x0 + t, t, scene.wall_height) if y0 == y1 else (t, y1 - y0 + t, scene.wall_height)
            walls.append((Part("box", ((x0 + x1) / 2, (y0 + y1) / 2, scene.wall_height / 2), size,
                               scene.wall_colour), np.eye(4)))
    stage.add("house/walls", *merged_mesh(walls))
    for f in scene.furniture.values():
        base = f"house/{f.room}/{f.name}"
        stage.place(base, pose_matrix(f.pose))
        stage.add(f"{base}/body", *merged_mesh([(part, np.eye(4)) for part in f.kind.parts]))
        if f.kind.door is not None:
            door = f"{base}/door"
            stage.add(f"{door}/body", *merged_mesh([(part, np.eye(4)) for part in f.kind.door_parts()]))
            rest = pose_matrix(f.pose.inverse() * f.door_pose(0.0))
            stage.place(door, rest)
            stage.start_track(door, "pose", rest)
    _draw_places(stage, scene)
    for o in scene.objects.values():
        geom, m = _part_geometry(o.kind.parts[0])
        stage.add(f"objects/{o.name}/body", geom, _material(o.kind.parts[0].colour), m)
        stage.place(f"objects/{o.name}", pose_matrix(o.pose))
        stage.start_track(f"objects/{o.name}", "pose", pose_matrix(o.pose))
    _draw_people(stage, scene)
    _draw_user(stage, scene)
    _draw_robot(stage, scene)


def _draw_people(stage: Stage, scene: Scene) -> None:
    """The people with clothing (an arena's), as SAPIEN builds them: the body in the
    clothing's colour and garment where their pose puts it, each arm as their gesture turns it."""
    for name in scene.people_facts:
        figure = scene.figure(name)
        stage.add(f"people/{name}/body", *merged_mesh([(part, np.eye(4)) for part in figure.body]),
                  pose_matrix(scene.figure_pose(name)))
        for limb in figure.limbs:
            stage.add(f"people/{name}/{limb.side}-arm", *merged_mesh([(part, np.eye(4)) for part in limb.parts]),
                      pose_matrix(scene.limb_pose(name, limb)))


def _draw_places(stage: Stage, scene: Scene) -> None:
    """The topological map on the floor: edges as thin blue bars, places as discs (doors orange)."""
    colour = (0.25, 0.45, 0.75)
    pieces: list[Piece] = []
    for a, b, _ in scene.edges:
        pa, pb = np.array((*scene.places[a].xy, 0.006)), np.array((*scene.places[b].xy, 0.006))
        length = float(np.linalg.norm(pb - pa))
        m = pose_matrix(Pose.of((pa + pb) / 2, quat_look(pb - pa)))
        pieces.append((Part("box", (0.0, 0.0, 0.0), (length, 0.025, 0.004), colour), m))
    for p in scene.places.values():
        r = 0.07 if p.stop else 0.1
        pieces.append((Part("cylinder", (*p.xy, 0.008), (2 * r, 2 * r, 0.006),
                            (0.95, 0.6, 0.2) if p.door else colour), np.eye(4)))
    stage.add("house/places", *merged_mesh(pieces))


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
    stage.add("robot/body", *merged_mesh(body))
    # the face looks along +x: the picture's x along +y, its y along +z
    turn = np.array([[0, 0, 1, 0], [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 0, 1]], float)
    for e in EXPRESSIONS:
        stage.add(f"robot/face/{e}", Plane(*FACE_SIZE), picture_material(face_png(e)),
                  tf.translation_matrix(FACE_AT) @ turn, visible=e == "neutral")
        stage.start_track(f"robot/face/{e}", "visible", e == "neutral")
    start = scene.start["robot"]
    xy = scene.places[start.at].xy
    m = pose_matrix(Pose.of((*xy, 0.0), yaw_quat(start.yaw)))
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


# ---------------------------------------------------------------------------- visualizers

def visualizer(zmq_url: str | None = None) -> meshcat.Visualizer:
    """A Visualizer on the meshcat server at ``zmq_url``, or (None) on a page of its own."""
    if zmq_url is None:
        return meshcat.Visualizer(window=_PageWindow())
    return meshcat.Visualizer(zmq_url=zmq_url)


def local_bridge(port: int | None) -> Any:
    """meshcat's server (its websocket bridge), its web page bound to 127.0.0.1 only; OSError
    when the port is taken."""
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    class LocalBridge(ZMQWebSocketBridge):
        def make_app(self) -> Any:
            app = super().make_app()
            listen = app.listen
            app.listen = lambda p, **kw: listen(p, address="127.0.0.1", **kw)
            return app

    return LocalBridge(host="127.0.0.1", port=port)


# ---------------------------------------------------------------------------- helpers the recorder draws with

def translation(p: Sequence[float]) -> np.ndarray:
    """The 4x4 transform that moves by ``p``."""
    return tf.translation_matrix(p)


def sphere(radius: float) -> g.Geometry:
    return g.Sphere(radius)


def flat_material(**props: Any) -> g.Material:
    """An unlit material (overlays that stand out)."""
    return g.MeshBasicMaterial(**props)
