"""The viewer's recorder: a session replayed on a :class:`~.stage.Stage`, the event stream
drawn as overlays.

It replays a session (:func:`~virbot_vr.app.session.run_session`) and, in step with the
simulation, moves what moves: the user's head and hands (from the trajectory), the objects, the
doors (``door_angles()`` through ``Placed.door_pose``) and the robot (all read from the
:class:`~virbot_vr.house.sim.Sim`). The event stream drives the overlays: the pointing ray and
its hit (ATTEND percepts), the robot's planned path (planner events with ``data["path"]``), the
object the robot holds, a caption panel fixed to the camera (what was heard, the CD understood,
the script step, what the robot does and says) and the robot's face: attentive while the user
speaks, content when a command is understood, puzzled when it asks again.

Two ways out, one recorder: :func:`record_page` writes a self-contained HTML page holding a
meshcat Animation of the whole session (keyframes at :data:`~.stage.FPS`, a timeline to
scrub), with no server; :func:`~.server.serve` plays the session live on meshcat's server.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from ..body.face import EXPRESSIONS, FACE_HOLD_S, expression_after
from ..core.errors import VirbotError
from ..core.events import Event
from ..core.geometry import Pose, quat_look, yaw_quat
from ..house.model import Part
from ..house.scene import Scene
from ..house.trajectory import HANDS, PoseRecord, open_trajectory
from .pictures import PANEL_PX, Caption, caption_png
from .stage import (
    CAMERA,
    FPS,
    Piece,
    Plane,
    Stage,
    aim_camera,
    draw_house,
    flat_material,
    merged_mesh,
    picture_material,
    pose_matrix,
    segment,
    sphere,
    translation,
    visualizer,
)
from .watch import Watched

if TYPE_CHECKING:
    from ..house.sim import Sim

RAY_S = 3.0
"""How long a pointing ray stays drawn after its ATTEND, seconds."""
SAYS_S = 5.0
"""How long the caption keeps what the robot said, seconds."""
HUD_DISTANCE = 0.2
"""How far in front of the camera the caption panel floats, metres (near plane 0.01)."""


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
        geom, m = segment(hand.p, hit, 0.015, 0.015)
        self.stage.add(f"overlays/ray/{n}", geom, flat_material(color=0xE02020), m, visible=False)
        s = sphere(0.07)
        self.stage.add(f"overlays/hit/{n}", s, flat_material(color=0xFF2020, opacity=0.75),
                       translation(hit), visible=False)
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
            m = pose_matrix(Pose.of((pa + pb) / 2, quat_look(pb - pa)))
            pieces.append((Part("box", (0.0, 0.0, 0.0), (float(np.linalg.norm(pb - pa)), 0.11, 0.012), colour), m))
        pieces.append((Part("cylinder", (*pts[-1], 0.02), (0.32, 0.32, 0.012), colour), np.eye(4)))
        self.stage.add(base, *merged_mesh(pieces, lit=False), visible=False)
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
            self.stage.add(path, Plane(wdt, h), picture_material(caption_png(c), depthTest=False, depthWrite=False),
                           translation((0.0, top - h / 2 - 0.004, -HUD_DISTANCE)),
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
        changes[("user/head", "pose")] = pose_matrix(pose.head)
        for h in HANDS:
            changes[(f"user/{h}", "pose")] = pose_matrix(pose.hands[h])
        gaze = pose.head.axis(0)
        yaw = math.atan2(gaze[1], gaze[0])
        a = scene.avatar
        drop = a.head_radius + a.body_size[1] / 2 + 0.1
        back = (pose.head.p[0] - 0.08 * math.cos(yaw), pose.head.p[1] - 0.08 * math.sin(yaw), pose.head.p[2] - drop)
        changes[("user/body", "pose")] = pose_matrix(Pose.of(back, yaw_quat(yaw)))
        for name in scene.objects:
            changes[(f"objects/{name}", "pose")] = pose_matrix(sim.object_pose(name))
        angles = sim.door_angles()
        for name, f in scene.furniture.items():
            if f.kind.door is not None:
                changes[(f"house/{f.room}/{name}/door", "pose")] = pose_matrix(
                    f.pose.inverse() * f.door_pose(angles[name]))
        changes[("robot", "pose")] = pose_matrix(sim.robot_pose)
        held = sim.robot_holds
        changes[("overlays/held", "visible")] = bool(held)
        if held:
            changes[("overlays/held", "pose")] = translation(sim.object_pose(held).p)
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


def play(stage: Stage, trajectory: str | Path, on_event: Callable[[Event], None] | None = None) -> Recorder:
    """Draw the house on ``stage`` and replay a session on it, frame by frame."""
    from ..app.house import House
    from ..app.session import run_session
    from ..house.loader import load_scene

    with open_trajectory(trajectory) as reader:
        header = reader.header
        poses = [r for r in reader if isinstance(r, PoseRecord)]
    if not poses:
        raise VirbotError("the trajectory has no pose records", str(trajectory))
    scene = load_scene(header.scene)
    draw_house(stage, scene)
    aim_camera(stage, (scene.size[0] / 2, -1.5, 9.5), scene)
    rec = Recorder(stage, scene, poses, header.user)
    rec.sim = (house := House(header.scene)).sim

    def heard(e: Event) -> None:
        rec.on_event(e)
        if on_event:
            on_event(e)

    # the proxy stands in for the Sim it wraps (every attribute is the Sim's own)
    watched = cast("Sim", Watched(rec.sim, on_idle=rec.on_frame))
    session = run_session(house, trajectory, on_event=heard, on_frame=rec.on_frame, sim=watched)
    rec.on_frame(session.end, last=True)  # the robot's last act (it put something down, say)
    return rec


# ---------------------------------------------------------------------------- the static page

def record_page(trajectory: str | Path, out: Path | None = None, fps: float = FPS) -> str:
    """The whole session as one self-contained HTML page (a meshcat Animation); written to
    ``out`` when given."""
    vis = visualizer()
    stage = Stage(vis, fps)
    play(stage, trajectory)
    stage.finish(play=True)
    html = vis.static_html()
    if out is not None:
        Path(out).write_text(html, encoding="utf-8")
    return html
