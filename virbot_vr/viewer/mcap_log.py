"""A session as an MCAP file for Foxglove: the house, who moved where, and the event stream.

The only module that imports ``mcap`` and ``foxglove_schemas_protobuf``. A replay runs the
normal way (:func:`~virbot_vr.app.session.run_session`, the events of ``virbot replay`` byte
for byte) with its Sim watched (:class:`~.watch.Watched`); each frame the Sim simulates is
sampled once it is whole, and the event stream goes out as it comes. Channels, all protobuf
with the Foxglove schemas:

- ``/tf`` (foxglove.FrameTransforms): ``user/head``, ``user/left_hand``, ``user/right_hand``
  at every pose record (full rate) and ``robot/base`` at every frame (user frames and the
  robot's idle steps after them), parent ``world``;
- ``/scene`` (foxglove.SceneUpdate): the house at t=0 (floors, walls, furniture, doors, objects,
  room names; the user and the robot drawn in their tf frames), then, at each frame where
  something moved, the entities that did (objects, doors, pushed chairs, people; the people
  first appear in the first frame's update);
- ``/events`` (foxglove.Log, INFO): every event, message its line, name its source;
- ``/replies`` (foxglove.Log, INFO): what the robot says (``say``) and answers (``answer``);
- ``/camera/<name>`` (foxglove.CompressedImage, png): pictures, only when asked for.

Times are simulation time: nanoseconds since the trajectory's start, on the Unix epoch
(Foxglove shows 1970-01-01 plus the session's seconds). Nothing else goes in (no clock, no
path), so the same trajectory gives the same bytes.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType, TracebackType
from typing import IO, TYPE_CHECKING, Any, cast

from foxglove_schemas_protobuf.Color_pb2 import Color
from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
from foxglove_schemas_protobuf.CubePrimitive_pb2 import CubePrimitive
from foxglove_schemas_protobuf.CylinderPrimitive_pb2 import CylinderPrimitive
from foxglove_schemas_protobuf.FrameTransform_pb2 import FrameTransform
from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
from foxglove_schemas_protobuf.Log_pb2 import Log
from foxglove_schemas_protobuf.Pose_pb2 import Pose as PosePb
from foxglove_schemas_protobuf.Quaternion_pb2 import Quaternion
from foxglove_schemas_protobuf.SceneEntity_pb2 import SceneEntity
from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
from foxglove_schemas_protobuf.SpherePrimitive_pb2 import SpherePrimitive
from foxglove_schemas_protobuf.TextPrimitive_pb2 import TextPrimitive
from foxglove_schemas_protobuf.Vector3_pb2 import Vector3
from google.protobuf import descriptor_pb2
from google.protobuf.descriptor import FileDescriptor
from google.protobuf.message import Message
from google.protobuf.timestamp_pb2 import Timestamp
from mcap.writer import CompressionType, Writer

from ..core.errors import VirbotError
from ..core.events import Event, Source
from ..core.geometry import Pose
from ..core.images import png_bytes
from ..house.model import Part
from ..house.scene import Scene
from ..house.trajectory import HANDS, Header, Trajectory, open_trajectory, resolve
from .watch import UserPose, Watched

if TYPE_CHECKING:
    from ..app.house import House
    from ..house.sim import Sim

TF, SCENE, EVENTS, REPLIES = "/tf", "/scene", "/events", "/replies"
CAMERA_TOPIC = "/camera/{}"
WORLD = "world"
HEAD, ROBOT = "user/head", "robot/base"
HAND_FRAMES = {h: f"user/{h}_hand" for h in HANDS}
REPLY_SOURCES = (Source.SAY, Source.ANSWER)
MOVED_M = 5e-4
"""How far an object or person must move (metres) for /scene to get an update."""
TURNED = 1e-4
"""How much a quaternion component or a door angle (radians) must change for an update."""
HAND_CUBE_M = 0.08
"""The edge of the cube a tracked hand is drawn as, metres."""


@dataclass(frozen=True)
class McapSummary:
    """What an MCAP file holds: messages per channel, and the frames it sampled."""

    path: Path
    messages: Mapping[str, int]
    """Topic -> how many messages were written on it (every channel of the file, 0 included)."""
    user_frames: int
    """Pose records replayed: each put the user's head and hands on /tf once."""
    frames: int
    """Frames sampled (user frames and the robot's idle steps): one /tf message each."""
    end: float
    """Simulation time of the last frame, seconds."""


# ---------------------------------------------------------------------------- protobuf helpers

def _file_descriptor_set(file: FileDescriptor) -> bytes:
    """The schema MCAP wants for a protobuf channel: the message's .proto and all it imports,
    each after the files it depends on (so a reader can build them in order)."""
    out = descriptor_pb2.FileDescriptorSet()
    seen: set[str] = set()

    def add(f: FileDescriptor) -> None:
        if f.name in seen:
            return
        seen.add(f.name)
        for dep in f.dependencies:
            add(dep)
        proto = out.file.add()
        f.CopyToProto(proto)

    add(file)
    return out.SerializeToString(deterministic=True)


def _ns(t: float) -> int:
    return max(0, round(t * 1e9))


def _stamp(ns: int) -> Timestamp:
    return Timestamp(seconds=ns // 1_000_000_000, nanos=ns % 1_000_000_000)


def _pose(p: Pose) -> PosePb:
    w, x, y, z = p.q  # ours are w-x-y-z, Foxglove's x-y-z-w
    return PosePb(position=Vector3(x=p.p[0], y=p.p[1], z=p.p[2]), orientation=Quaternion(x=x, y=y, z=z, w=w))


def _colour(rgb: Iterable[float], a: float = 1.0) -> Color:
    r, g, b = rgb
    return Color(r=r, g=g, b=b, a=a)


def _entity(ns: int, frame: str, id: str, parts: Iterable[tuple[Part, Pose]], locked: bool = False,
            texts: Iterable[TextPrimitive] = ()) -> SceneEntity:
    """An entity of primitives: each part at ``pose * part.centre`` in ``frame``."""
    e = SceneEntity(timestamp=_stamp(ns), frame_id=frame, id=id, frame_locked=locked, texts=list(texts))
    for part, at in parts:
        pose = _pose(at * Pose.of(part.centre, (1.0, 0.0, 0.0, 0.0)))
        size = Vector3(x=part.size[0], y=part.size[1], z=part.size[2])
        if part.shape == "sphere":
            e.spheres.append(SpherePrimitive(pose=pose, size=size, color=_colour(part.colour)))
        elif part.shape == "cylinder":
            e.cylinders.append(CylinderPrimitive(pose=pose, size=size, bottom_scale=1.0, top_scale=1.0,
                                                 color=_colour(part.colour)))
        else:
            e.cubes.append(CubePrimitive(pose=pose, size=size, color=_colour(part.colour)))
    return e


_ORIGIN = Pose()


# ---------------------------------------------------------------------------- the writer

class McapLog:
    """An MCAP file written as a session runs: :meth:`watch` the session's Sim, feed it every
    event with :meth:`on_event`, then :meth:`close` (or use it as a context manager: the file
    is finished even when the session fails, so what was written before is readable).

    ``snapshots_every``: a picture from ``camera`` (``size`` pixels) every that many seconds
    of simulation time, on ``/camera/<camera>``; that needs a visual Sim.
    """

    def __init__(self, out: Path, scene: Scene, *, snapshots_every: float | None = None, camera: str = "kitchen",
                 size: tuple[int, int] = (640, 480), metadata: Mapping[str, str] | None = None) -> None:
        self.path = Path(out)
        self.scene = scene
        self.every = snapshots_every
        self.camera, self.size = camera, size
        if snapshots_every is not None and not snapshots_every > 0:
            raise VirbotError(f"snapshots every {snapshots_every:g} s: the interval must be positive")
        if snapshots_every is not None and camera not in scene.cameras:
            raise VirbotError(f"unknown camera {camera!r} (cameras: {', '.join(scene.cameras)})")
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._file: IO[bytes] = open(self.path, "wb")
        except OSError as e:
            raise VirbotError(f"cannot write the MCAP file: {e.strerror or e}", str(self.path)) from None
        self._writer = Writer(self._file, compression=CompressionType.ZSTD)
        self._writer.start(profile="", library="virbot-vr")
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._counts: dict[str, int] = {}
        self._last_ns: dict[str, int] = {}
        self._sim: Any = None
        self._pending: tuple[float, UserPose | None] | None = None
        self._placed: dict[str, tuple[float, ...]] = {}
        self.user_frames = 0
        self.frames = 0
        self.end = 0.0
        self._next_shot = 0.0
        self._closed = False
        if metadata:
            self._writer.add_metadata("virbot", dict(sorted(metadata.items())))
        # every channel from the start, so a layout finds /replies in a session the robot never spoke in
        channels: list[tuple[str, type[Message]]] = [(TF, FrameTransforms), (SCENE, SceneUpdate), (EVENTS, Log),
                                                     (REPLIES, Log)]
        if snapshots_every is not None:
            channels.append((CAMERA_TOPIC.format(camera), CompressedImage))
        for topic, message in channels:
            self._channel(topic, message)
        self._house()

    # -- the file
    def _channel(self, topic: str, message: type[Message]) -> int:
        if topic not in self._channels:
            d = message.DESCRIPTOR
            if d.full_name not in self._schemas:
                self._schemas[d.full_name] = self._writer.register_schema(
                    d.full_name, "protobuf", _file_descriptor_set(d.file))
            self._channels[topic] = self._writer.register_channel(topic, "protobuf", self._schemas[d.full_name])
            self._counts[topic] = 0
        return self._channels[topic]

    def _write(self, topic: str, t: float, message: Message) -> None:
        """One message at simulation time ``t``; a channel's times never go back (the stream is
        in time order already: this only guards the file's promise)."""
        ns = max(_ns(t), self._last_ns.get(topic, 0))
        self._last_ns[topic] = ns
        n = self._counts[topic]
        self._writer.add_message(self._channel(topic, type(message)), log_time=ns, publish_time=ns, sequence=n,
                                 data=message.SerializeToString(deterministic=True))
        self._counts[topic] = n + 1

    def close(self, sample: bool = True) -> McapSummary:
        """Sample the last frame (unless told not to: the session failed), finish the file;
        what it holds."""
        if not self._closed:
            self._closed = True
            try:
                if sample:
                    self._flush()
                self._writer.finish()
            finally:
                self._file.close()
        return McapSummary(self.path, MappingProxyType(dict(self._counts)), self.user_frames,
                           self.frames, self.end)

    def __enter__(self) -> McapLog:
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close(sample=kind is None)

    # -- the stream
    def on_event(self, e: Event) -> None:
        """Every event on /events; the robot's words and answers on /replies too."""
        ns = _ns(e.t)
        self._write(EVENTS, e.t, Log(timestamp=_stamp(ns), level=Log.INFO, message=e.line(), name=str(e.source)))
        if e.source in REPLY_SOURCES:
            self._write(REPLIES, e.t, Log(timestamp=_stamp(ns), level=Log.INFO, message=e.text or e.line(),
                                          name=str(e.source)))

    # -- the frames
    def watch(self, sim: Sim) -> Sim:
        """``sim`` seen through a proxy that has each of its frames sampled into the file."""
        self._sim = sim
        return cast("Sim", Watched(sim, before=self._frame))

    def _frame(self, t: float, user: UserPose | None) -> None:
        """A new frame is about to be simulated: the one before it is whole, sample it."""
        self._flush()
        self._pending = (t, user)

    def _flush(self) -> None:
        if self._pending is None or self._sim is None:
            return
        (t, user), self._pending = self._pending, None
        sim, ns = self._sim, _ns(t)
        stamp = _stamp(ns)
        tf = FrameTransforms()
        if user is not None:
            head, hands = user
            tf.transforms.append(_transform(stamp, HEAD, head))
            for h in HANDS:
                tf.transforms.append(_transform(stamp, HAND_FRAMES[h], hands[h]))
            self.user_frames += 1
        tf.transforms.append(_transform(stamp, ROBOT, sim.robot_pose))
        self._write(TF, t, tf)
        self.frames += 1
        self.end = t
        moved = self._moved(ns)
        if moved:
            self._write(SCENE, t, SceneUpdate(entities=moved))
        if self.every is not None and t + 1e-9 >= self._next_shot:
            png = png_bytes(sim.render(self.camera, *self.size))
            self._write(CAMERA_TOPIC.format(self.camera), t,
                        CompressedImage(timestamp=stamp, frame_id=f"camera/{self.camera}", data=png, format="png"))
            self._next_shot = (math.floor(t / self.every + 1e-6) + 1) * self.every

    # -- the house
    def _changed(self, id: str, key: tuple[float, ...]) -> bool:
        old = self._placed.get(id)
        if old is not None and all(abs(a - b) < (MOVED_M if i < 3 else TURNED) for i, (a, b) in
                                   enumerate(zip(old, key))):
            return False
        self._placed[id] = key
        return True

    def _moved(self, ns: int) -> list[SceneEntity]:
        """Entities for the objects, pushed furniture, doors and people that moved since they
        were last drawn."""
        sim, scene, out = self._sim, self.scene, []
        for name, o in scene.objects.items():
            pose = sim.object_pose(name)
            if self._changed(f"objects/{name}", (*pose.p, *pose.q)):
                out.append(_entity(ns, WORLD, f"objects/{name}", [(o.kind.parts[0], pose)]))
        for name in sim.moving:  # furniture the robot can push (a chair)
            f, pose = scene.furniture[name], sim.furniture_pose(name)
            if self._changed(f"house/{f.room}/{name}", (*pose.p, *pose.q)):
                out.append(_entity(ns, WORLD, f"house/{f.room}/{name}", [(p, pose) for p in f.kind.parts]))
        angles = sim.door_angles()
        for name, f in scene.furniture.items():
            if f.kind.door is not None and name in angles and self._changed(_door_id(f.room, name),
                                                                             (0, 0, 0, angles[name])):
                out.append(self._door(ns, name, angles[name]))
        for name in self._people():
            pose = sim.person_pose(name)
            if self._changed(f"people/{name}", (*pose.p, *pose.q)):
                out.append(self._person(ns, name, pose, {limb.side: sim.limb_pose(name, limb.side)
                                                         for limb in scene.figure(name).limbs}))
        return out

    def _people(self) -> list[str]:
        """Everyone the house shows but the user (the user is the tracked avatar)."""
        return [n for n in self.scene.start if n in self.scene.people and n != self._sim.user]

    def _door(self, ns: int, name: str, angle: float) -> SceneEntity:
        f = self.scene.furniture[name]
        return _entity(ns, WORLD, _door_id(f.room, name), [(p, f.door_pose(angle)) for p in f.kind.door_parts()])

    def _person(self, ns: int, name: str, pose: Pose, limbs: Mapping[str, Pose]) -> SceneEntity:
        figure = self.scene.figure(name)
        parts = [(p, pose) for p in figure.body]
        parts += [(p, limbs[limb.side]) for limb in figure.limbs for p in limb.parts]
        return _entity(ns, WORLD, f"people/{name}", parts)

    def _house(self) -> None:
        """The house at t=0, as the scene puts it: one SceneUpdate."""
        s, ns = self.scene, 0
        w, d = s.size
        r0, g0, b0 = s.floor_colour
        floors = [(Part("box", (w / 2, d / 2, -0.06), (w + 1.0, d + 1.0, 0.1), (0.8 * r0, 0.8 * g0, 0.8 * b0)),
                   _ORIGIN)]
        labels = []
        for room in s.rooms:
            x0, y0, x1, y1 = room.rect
            floors.append((Part("box", ((x0 + x1) / 2, (y0 + y1) / 2, -0.01), (x1 - x0, y1 - y0, 0.02),
                                s.floor_colour), _ORIGIN))
            labels.append(TextPrimitive(pose=_pose(Pose.of(((x0 + x1) / 2, (y0 + y1) / 2, s.wall_height + 0.3))),
                                        billboard=True, font_size=0.3, color=_colour((0.1, 0.1, 0.1)),
                                        text=room.name))
        entities = [_entity(ns, WORLD, "house/floor", floors, texts=labels)]
        t = s.wall_thickness
        walls = []
        for wall in s.walls:
            for x0, y0, x1, y1 in wall.pieces():
                size = (x1 - x0 + t, t, s.wall_height) if y0 == y1 else (t, y1 - y0 + t, s.wall_height)
                walls.append((Part("box", ((x0 + x1) / 2, (y0 + y1) / 2, s.wall_height / 2), size, s.wall_colour),
                              _ORIGIN))
        entities.append(_entity(ns, WORLD, "house/walls", walls))
        for name, f in s.furniture.items():
            entities.append(_entity(ns, WORLD, f"house/{f.room}/{name}", [(p, f.pose) for p in f.kind.parts]))
            self._placed[f"house/{f.room}/{name}"] = (*f.pose.p, *f.pose.q)
            if f.kind.door is not None:
                entities.append(self._door(ns, name, 0.0))
                self._placed[_door_id(f.room, name)] = (0, 0, 0, 0.0)
        for name, o in s.objects.items():
            entities.append(_entity(ns, WORLD, f"objects/{name}", [(o.kind.parts[0], o.pose)]))
            self._placed[f"objects/{name}"] = (*o.pose.p, *o.pose.q)
        a = s.avatar
        entities.append(_entity(ns, HEAD, "user/head", [(Part("sphere", (0.0, 0.0, 0.0), (2 * a.head_radius,) * 3,
                                                              a.skin_colour), _ORIGIN)], locked=True))
        for h in HANDS:
            entities.append(_entity(ns, HAND_FRAMES[h], f"user/{h}_hand",
                                    [(Part("box", (0.0, 0.0, 0.0), (HAND_CUBE_M,) * 3, a.skin_colour), _ORIGIN)],
                                    locked=True))
        r = s.robot
        body = [*r.parts, Part("box", r.hand, r.hand_size, r.hand_colour)]
        entities.append(_entity(ns, ROBOT, "robot", [(p, _ORIGIN) for p in body], locked=True))
        self._write(SCENE, 0.0, SceneUpdate(entities=entities))


def _door_id(room: str, name: str) -> str:
    return f"house/{room}/{name}/door"


def _transform(stamp: Timestamp, frame: str, pose: Pose) -> FrameTransform:
    w, x, y, z = pose.q
    return FrameTransform(timestamp=stamp, parent_frame_id=WORLD, child_frame_id=frame,
                          translation=Vector3(x=pose.p[0], y=pose.p[1], z=pose.p[2]),
                          rotation=Quaternion(x=x, y=y, z=z, w=w))


# ---------------------------------------------------------------------------- a replay

def write_mcap(trajectory: str | Path | Trajectory, out: Path, *, house: House | None = None,
               snapshots_every: float | None = None, camera: str = "kitchen", size: tuple[int, int] = (640, 480),
               on_event: Callable[[Event], None] | None = None) -> McapSummary:
    """Replay ``trajectory`` as ``virbot replay`` does (in ``house``, else one built for it:
    visual when pictures are asked for) and write the session to ``out``; every event also goes
    to ``on_event``. What the file holds."""
    from ..app.house import House
    from ..app.session import run_session

    if not isinstance(trajectory, Trajectory):
        trajectory = resolve(trajectory)
        with open_trajectory(trajectory) as reader:
            header = reader.header
    else:
        header = trajectory.header
    if house is None:
        house = House.for_trajectory(trajectory, visual=snapshots_every is not None)
    if snapshots_every is not None and not house.sim.visual:
        raise VirbotError(f"cannot take snapshots: {house.sim.why_not_visual}")
    with McapLog(out, house.scene, snapshots_every=snapshots_every, camera=camera, size=size,
                 metadata=header_metadata(header)) as log:

        def heard(e: Event) -> None:
            log.on_event(e)
            if on_event is not None:
                on_event(e)

        run_session(house, trajectory, on_event=heard, keep_events=False, sim=log.watch(house.sim))
    return log.close()


def header_metadata(h: Header) -> dict[str, str]:
    """The trajectory's header, as MCAP metadata (strings); the time base said once."""
    return session_metadata(h.scene, h.user, "the trajectory's", {**h.extra, "rate_hz": f"{h.rate_hz:g}"})


def session_metadata(scene: str, user: str, start: str = "the session's",
                     more: Mapping[str, object] | None = None) -> dict[str, str]:
    """What a file's ``virbot`` metadata says of its session (strings): the scene, who the
    user is, what else is known (a header's other keys, whatever they are called), and the
    time base."""
    return {**{k: str(v) for k, v in (more or {}).items()}, "scene": scene, "user": user,
            "time": f"simulation seconds since {start} start, on the Unix epoch"}
