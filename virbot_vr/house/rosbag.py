"""ROS 2 bags in: a VR user recorded with ``ros2 bag record``, as a trajectory.

The one module that imports rosbags (pure Python: no ROS install). A bag is a rosbag2 folder
(metadata.yaml and its sqlite3 ``.db3`` or ``.mcap`` files) or one ``.db3`` or ``.mcap``
file. What is read:

- Head and hands: each named by where its poses come from. A name starting with ``/`` is a
  topic of ``geometry_msgs/msg/PoseStamped`` (``header.frame_id`` the world frame, or empty);
  any other name is a tf frame (ROS 2 frame names have no leading slash), read from ``/tf``
  (``tf2_msgs/msg/TFMessage``): the transforms whose ``child_frame_id`` is that frame and
  whose ``header.frame_id`` is the world frame. No tf chains: a hand given relative to the
  head or to a tracking origin is refused, naming the parent it has. Poses count at their
  ``header.stamp``.
- One pose record per head stamp at which both hands are tracked (a hand sample at or before
  it and one at or after it): each hand interpolated between those two samples (position
  linearly, orientation by normalised lerp), however far apart they are; ``t`` = 0 at the
  first such stamp. ``rate_hz``: the median spacing of those stamps, unless given (then it
  must agree, as a trajectory file's must).
- Grips, optional: ``std_msgs/msg/Float32`` topics, 0 open .. 1 closed, each value held from
  its message to the next; a hand without a grip topic is open (0).
- Speech, optional: a ``std_msgs/msg/String`` topic, each non-empty message a one-item N-best
  list (score 1.0) whose ``t`` is the message's time; the words' end is estimated from them,
  as for any speech record without one. Words before the first pose record come at t = 0.
- Messages without a stamp (grips, speech) are timed by the bag (when the recorder got
  them), put on the poses' clock by the head's median delay (bag time minus stamp), so a
  headset whose clock is not the recorder's still lines up.

The frame is ROS's own (REP-103: x forward, z up, metres), the project's too: only the
quaternions change order, ROS (x, y, z, w) to (w, x, y, z). No axes are turned: the head's +x
must be the gaze and a hand's +x run along its index finger, as in a trajectory file. Every record then passes a
trajectory file's checks (finite numbers, unit quaternions, inside the house). A mistake in
the bag is a VirbotError naming the bag (and the topic or frame); the bag is never written.
"""

from __future__ import annotations

import json
import sqlite3
import struct
from bisect import bisect_left
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from types import MappingProxyType
from typing import Any

from rosbags.interfaces import Connection
from rosbags.rosbag2 import Reader, ReaderError
from rosbags.serde import SerdeError
from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.store import Typestore

from ..core.errors import VirbotError
from ..core.files import display
from .loader import house_extent
from .trajectory import (
    FORMAT,
    HANDS,
    MAX_RATE_HZ,
    RATE_LEAST,
    RATE_TOLERANCE,
    VERSION,
    Header,
    Record,
    Trajectory,
    _Checker,
    parse_header,
)

WORLD = "world"
"""The world frame's default name: the parent of every transform and pose read."""
TF_TOPIC = "/tf"
TF_TYPE = "tf2_msgs/msg/TFMessage"
POSE_TYPE = "geometry_msgs/msg/PoseStamped"
SPEECH_TYPE = "std_msgs/msg/String"
GRIP_TYPE = "std_msgs/msg/Float32"
SPEECH_SCORE = 1.0
"""The score of the one hypothesis a String message gives: it carries no confidence."""
GRIP_DIGITS = 6
"""A Float32 grip is rounded to this many decimals: what a float32 holds of the value sent."""
PARTS = ("head", *HANDS)
_BAD_BAG = (ReaderError, SerdeError, OSError, sqlite3.Error, struct.error, EOFError, ValueError, KeyError,
            IndexError, TypeError, AttributeError)
"""What rosbags lets out of a corrupt or foreign file (it checks little of what it reads)."""
_SHOWN_NAMES = 12
"""How many of a bag's topics or frames an error lists."""

Vec7 = tuple[float, float, float, float, float, float, float]
"""x, y, z (metres), qw, qx, qy, qz: a trajectory's pose list."""


@dataclass(frozen=True)
class Source:
    """Where one body part's poses come from: a PoseStamped topic (``/...``) or a tf frame."""

    part: str
    name: str

    @property
    def is_topic(self) -> bool:
        return self.name.startswith("/")

    def __str__(self) -> str:
        return f"topic {self.name}" if self.is_topic else f"tf frame {self.name!r}"


@dataclass
class _Recording:
    """What the bag's messages gave, collected in one pass (bag order, not yet sorted)."""

    poses: dict[str, list[tuple[int, Vec7]]] = field(default_factory=lambda: {p: [] for p in PARTS})
    """Per part: (header stamp in ns, pose)."""
    head_delays: list[int] = field(default_factory=list)
    """Bag time minus stamp of each head pose (ns): the one clock to the other."""
    words: list[tuple[int, str]] = field(default_factory=list)
    """(bag time in ns, text) of each speech message."""
    grips: dict[str, list[tuple[int, float]]] = field(default_factory=lambda: {h: [] for h in HANDS})
    """Per hand: (bag time in ns, grip)."""
    parents: dict[str, set[str]] = field(default_factory=dict)
    """Per frame wanted: the parents it came with other than the world frame."""
    frames: set[str] = field(default_factory=set)
    """Every child frame /tf holds (named in an error when a wanted one is missing)."""


def import_bag(bag: Path, user: str, head: str, left: str, right: str, *, scene: str = "kitchen",
               speech: str | None = None, grip_left: str | None = None, grip_right: str | None = None,
               rate_hz: float | None = None, world: str = WORLD) -> Trajectory:
    """A VR user's ROS 2 bag as a trajectory (the rules in the module's docstring): ``head``,
    ``left`` and ``right`` each a tf frame or, starting with ``/``, a PoseStamped topic;
    ``speech`` a String topic; ``grip_left`` and ``grip_right`` Float32 topics."""
    bag = Path(bag)
    where = display(bag)
    try:
        parse_header(json.dumps({"format": FORMAT, "version": VERSION, "scene": scene, "user": user,
                                 "rate_hz": 1.0 if rate_hz is None else rate_hz}), where)
    except VirbotError as e:
        raise VirbotError(e.message, where) from None
    world = world.strip("/")
    if not world:
        raise VirbotError("the world frame needs a name", where)
    sources = {p: Source(p, n.strip()) for p, n in zip(PARTS, (head, left, right), strict=True)}
    for s in sources.values():
        if not s.name or s.name == "/":
            raise VirbotError(f"the {s.part} needs a tf frame or a topic (/name)", where)
    grip_topics = {h: t for h, t in zip(HANDS, (grip_left, grip_right), strict=True) if t is not None}
    for h, t in grip_topics.items():
        if not t.startswith("/"):
            raise VirbotError(f"the {h} grip is a topic, named from the root (/{t})", where)
    if speech is not None and not speech.startswith("/"):
        raise VirbotError(f"speech is a topic, named from the root (/{speech})", where)
    recording = _read(bag, where, sources, speech, grip_topics, world)
    return _trajectory(bag, where, scene, user, sources, speech, grip_topics, recording, rate_hz)


# ------------------------------------------------------------------------------- reading

@cache
def _typestore() -> Typestore:
    """Humble's message definitions: the five types read here are the same in every ROS 2."""
    return get_typestore(Stores.ROS2_HUMBLE)


def _one_line(e: BaseException) -> str:
    text = " ".join(str(e).split()) or type(e).__name__
    return text if len(text) <= 200 else text[:197] + "..."


def _listed(names: Sequence[str]) -> str:
    shown = sorted(names)[:_SHOWN_NAMES]
    more = f", and {len(names) - len(shown)} more" if len(names) > len(shown) else ""
    return (", ".join(shown) + more) if shown else "none"


def _open(bag: Path, where: str) -> Reader:
    if not bag.exists():
        raise VirbotError("no such bag", where)
    if bag.is_dir() and not (bag / "metadata.yaml").is_file():
        raise VirbotError("not a ROS 2 bag: its folder holds no metadata.yaml", where)
    if not bag.is_dir() and bag.suffix not in (".db3", ".mcap"):
        raise VirbotError("not a ROS 2 bag: give the bag's folder, or one .db3 or .mcap file", where)
    try:
        reader = Reader(bag)
        reader.open()
    except _BAD_BAG as e:
        raise VirbotError(f"not a readable ROS 2 bag ({_one_line(e)})", where) from None
    return reader


def _messages(reader: Reader, connections: list[Connection], where: str) -> Iterator[tuple[Connection, int, Any]]:
    """The bag's messages on ``connections``, decoded; a corrupt one is a VirbotError."""
    stream = reader.messages(connections=connections)
    store = _typestore()
    while True:
        try:
            item = next(stream, None)
        except _BAD_BAG as e:
            raise VirbotError(f"a corrupt bag ({_one_line(e)})", where) from None
        if item is None:
            return
        conn, time_ns, raw = item
        try:
            msg: Any = store.deserialize_cdr(raw, conn.msgtype)
        except _BAD_BAG as e:
            raise VirbotError(f"a corrupt {conn.msgtype} message in {conn.topic} ({_one_line(e)})", where) from None
        yield conn, time_ns, msg


def _stamp_ns(msg: Any) -> int:
    return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)


def _vec7(position: Any, rotation: Any) -> Vec7:
    """A ROS position and (x, y, z, w) quaternion as a trajectory's [x, y, z, qw, qx, qy, qz]."""
    return (float(position.x), float(position.y), float(position.z),
            float(rotation.w), float(rotation.x), float(rotation.y), float(rotation.z))


def _read(bag: Path, where: str, sources: Mapping[str, Source], speech: str | None,
          grip_topics: Mapping[str, str], world: str) -> _Recording:
    """One pass over the messages of the topics named; every topic checked for its type first."""
    wanted: list[tuple[str, str, str]] = []  # topic, message type, what it is for
    frames: dict[str, list[str]] = {}  # tf frame -> the parts it places
    for s in sources.values():
        if not s.is_topic:
            frames.setdefault(s.name, []).append(s.part)
    if frames:
        wanted.append((TF_TOPIC, TF_TYPE, f"the tf of {', '.join(map(repr, frames))}"))
    wanted += [(s.name, POSE_TYPE, f"the {s.part}'s poses") for s in sources.values() if s.is_topic]
    if speech is not None:
        wanted.append((speech, SPEECH_TYPE, "speech"))
    wanted += [(t, GRIP_TYPE, f"the {h} grip") for h, t in grip_topics.items()]
    roles: dict[str, list[str]] = {}  # topic -> the parts whose poses it gives
    for s in sources.values():
        if s.is_topic:
            roles.setdefault(s.name, []).append(s.part)

    reader = _open(bag, where)
    try:
        topics = reader.topics
        connections: dict[str, list[Connection]] = {}
        for topic, msgtype, purpose in wanted:
            info = topics.get(topic)
            if info is None:
                hint = (" (a tf frame is named without a leading /)" if msgtype == POSE_TYPE and TF_TOPIC in topics
                        else "")
                raise VirbotError(f"no topic {topic} ({purpose}) in the bag (its topics: {_listed(list(topics))})"
                                  f"{hint}", where)
            if info.msgtype != msgtype:
                raise VirbotError(f"topic {topic} holds {info.msgtype or 'messages of several types'}, not "
                                  f"{msgtype} ({purpose})", where)
            connections[topic] = info.connections
        got = _Recording()
        for conn, time_ns, msg in _messages(reader, [c for cs in connections.values() for c in cs], where):
            if conn.msgtype == TF_TYPE:
                _transforms(msg, time_ns, frames, world, got, where)
            elif conn.msgtype == POSE_TYPE:
                frame = str(msg.header.frame_id).strip("/")
                if frame and frame != world:
                    raise VirbotError(f"topic {conn.topic} gives poses in frame {frame!r}, not in the world frame "
                                      f"{world!r}", where)
                stamp = _stamp_ns(msg)
                if stamp <= 0:
                    raise VirbotError(f"topic {conn.topic}: a pose without a header.stamp", where)
                for part in roles.get(conn.topic, ()):
                    got.poses[part].append((stamp, _vec7(msg.pose.position, msg.pose.orientation)))
                    if part == "head":
                        got.head_delays.append(time_ns - stamp)
            elif conn.msgtype == SPEECH_TYPE and conn.topic == speech:
                if str(msg.data).strip():
                    got.words.append((time_ns, " ".join(str(msg.data).split())))
            elif conn.msgtype == GRIP_TYPE:
                for h, t in grip_topics.items():
                    if t == conn.topic:
                        got.grips[h].append((time_ns, round(float(msg.data), GRIP_DIGITS)))
    finally:
        reader.close()
    for s in sources.values():
        if got.poses[s.part]:
            continue
        if s.is_topic:
            raise VirbotError(f"topic {s.name} (the {s.part}'s poses) holds no messages", where)
        if got.parents.get(s.name):
            raise VirbotError(f"tf frame {s.name!r} (the {s.part}) in {TF_TOPIC} is given relative to "
                              f"{_listed(list(got.parents[s.name]))}, not to the world frame {world!r} (only "
                              f"transforms straight from the world frame are read)", where)
        raise VirbotError(f"no transform to tf frame {s.name!r} (the {s.part}) in {TF_TOPIC} (its frames: "
                          f"{_listed(list(got.frames))})", where)
    return got


def _transforms(msg: Any, time_ns: int, frames: Mapping[str, list[str]], world: str, got: _Recording,
                where: str) -> None:
    """The transforms of one TFMessage that place a wanted frame in the world."""
    for tr in msg.transforms:
        child = str(tr.child_frame_id).strip("/")
        got.frames.add(child)
        parts = frames.get(child)
        if parts is None:
            continue
        parent = str(tr.header.frame_id).strip("/")
        if parent != world:
            got.parents.setdefault(child, set()).add(parent or "''")
            continue
        stamp = _stamp_ns(tr)
        if stamp <= 0:
            raise VirbotError(f"{TF_TOPIC}: a transform to tf frame {child!r} without a header.stamp", where)
        for part in parts:
            got.poses[part].append((stamp, _vec7(tr.transform.translation, tr.transform.rotation)))
            if part == "head":
                got.head_delays.append(time_ns - stamp)


# ------------------------------------------------------------------------------- sampling

def _stamp(ns: int) -> str:
    """A stamp as ROS prints it: seconds and nanoseconds."""
    return f"{ns // 1_000_000_000}.{ns % 1_000_000_000:09d}"


def _series(samples: list[tuple[int, Vec7]]) -> tuple[list[int], list[Vec7]]:
    """Sorted by stamp, one pose a stamp (the bag's last for it)."""
    by_stamp = dict(sorted(samples, key=lambda s: s[0]))  # sorted() is stable: a later duplicate wins
    return list(by_stamp), list(by_stamp.values())


def _blend(a: Vec7, b: Vec7, u: float) -> Vec7:
    """Between two poses, ``u`` of the way: position linearly, orientation by normalised lerp
    the shorter way round (samples a frame or two apart turn little, so slerp buys nothing)."""
    sign = -1.0 if sum(x * y for x, y in zip(a[3:], b[3:], strict=True)) < 0 else 1.0
    q = [x + (sign * y - x) * u for x, y in zip(a[3:], b[3:], strict=True)]
    n = sum(v * v for v in q) ** 0.5
    if n > 0:
        q = [v / n for v in q]
    p = [x + (y - x) * u for x, y in zip(a[:3], b[:3], strict=True)]
    return (p[0], p[1], p[2], q[0], q[1], q[2], q[3])


def _at(stamps: list[int], poses: list[Vec7], ns: int) -> Vec7 | None:
    """The pose at stamp ``ns``: a sample's own, or between the two around it; None outside them."""
    i = bisect_left(stamps, ns)
    if i < len(stamps) and stamps[i] == ns:
        return poses[i]
    if i == 0 or i == len(stamps):
        return None
    a, b = stamps[i - 1], stamps[i]
    return _blend(poses[i - 1], poses[i], (ns - a) / (b - a))


def _held(times: list[int], values: list[float], ns: int) -> float:
    """The last value given at or before ``ns``; open (0) before the first."""
    i = bisect_left(times, ns + 1)
    return values[i - 1] if i else 0.0


def _trajectory(bag: Path, where: str, scene: str, user: str, sources: Mapping[str, Source], speech: str | None,
                grip_topics: Mapping[str, str], got: _Recording, rate_hz: float | None) -> Trajectory:
    """The records: one a head stamp at which both hands are tracked, speech among them."""
    series = {p: _series(got.poses[p]) for p in PARTS}
    samples: list[tuple[int, Vec7, Vec7, Vec7]] = []
    for ns, head in zip(*series["head"], strict=True):
        left, right = (_at(*series[h], ns) for h in HANDS)
        if left is not None and right is not None:
            samples.append((ns, head, left, right))
    if not samples:
        spans = "; ".join(f"{sources[p]} from {_stamp(series[p][0][0])} to {_stamp(series[p][0][-1])} s"
                          for p in PARTS)
        raise VirbotError(f"no head pose while both hands are tracked ({spans})", where)
    stamps = [s[0] for s in samples]
    gaps = sorted(b - a for a, b in zip(stamps, stamps[1:]))
    if not gaps and rate_hz is None:
        raise VirbotError("one pose record only: its rate cannot be measured (give rate_hz)", where)
    if gaps:
        spacing = gaps[len(gaps) // 2] / 1e9
        measured = 1.0 / spacing
        if rate_hz is None:
            if measured > MAX_RATE_HZ:
                raise VirbotError(f"the head's poses ({sources['head']}) come {measured:.4g} times a second: more "
                                  f"than {MAX_RATE_HZ:g}", where)
            rate_hz = round(measured, 3)
        elif len(gaps) >= RATE_LEAST and abs(measured / rate_hz - 1.0) > RATE_TOLERANCE:
            raise VirbotError(f"rate_hz is {rate_hz:g}, but the head's poses ({sources['head']}) come "
                              f"{measured:.4g} times a second (median spacing {spacing:.4g} s)", where)
    assert rate_hz is not None
    delays = sorted(got.head_delays)
    delay = delays[len(delays) // 2]
    t0 = stamps[0]
    grips = {h: ([t - delay for t, _ in g], [v for _, v in g])
             for h, g in ((h, sorted(got.grips[h], key=lambda s: s[0])) for h in HANDS)}
    items: list[tuple[float, int, int, dict[str, Any]]] = []  # t, speech first at a tie, stamp, record
    for ns, head, left, right in samples:
        t = round((ns - t0) / 1e9, 9)
        items.append((t, 1, ns, {"t": t, "head": list(head), "left": list(left), "right": list(right),
                                 "grip": {h: _held(*grips[h], ns) for h in HANDS}}))
    for time_ns, text in got.words:
        ns = time_ns - delay
        t = max(0.0, round((ns - t0) / 1e9, 9))
        items.append((t, 0, ns, {"t": t, "speech": {"nbest": [[text, SPEECH_SCORE]]}}))
    items.sort(key=lambda i: (i[0], i[1]))
    check = _Checker(where, bag.parent, house_extent(scene), None, None)
    records: list[Record] = []
    for n, (_, is_pose, ns, obj) in enumerate(items, 1):
        try:
            records.append(check.record(json.dumps(obj), n))
        except VirbotError as e:
            blame = _blame(e.message, sources, grip_topics) if is_pose else f"topic {speech}"
            raise VirbotError(f"{e.message} ({blame}stamp {_stamp(ns)} s)", where) from None
    return Trajectory(Header(scene, user, rate_hz, MappingProxyType({"source": bag.name})),
                      tuple(records), where)


def _blame(message: str, sources: Mapping[str, Source], grip_topics: Mapping[str, str]) -> str:
    """Where the pose record a trajectory check refused came from, by the part its message
    names first (``left holds ...``, ``grip right must ...``)."""
    words = message.split()
    if len(words) > 1 and words[0] == "grip" and words[1] in grip_topics:
        return f"topic {grip_topics[words[1]]}, "
    return f"{sources[words[0]]}, " if words and words[0] in sources else ""
