"""The user simulator: trajectories acted out from a storyboard.

A story (``scenes/<scene>/stories/*.toml``) is a list of steps: walk to a place, look at,
point at, grab, open a door, pour, put down, say. The simulator turns them into poses at
the trajectory's rate: walking along the shortest path of the place graph with a speed ramp
and a slight head bob, the head turning towards what matters, hands reaching on minimum-jerk
paths. Optional seeded noise jitters the poses and turns each pointing gesture off target.

A story's header: ``user``, ``start`` (a place), ``yaw`` (degrees), ``seated``, ``rate_hz``,
``seed``, ``jitter`` (metres), ``pointing_noise`` and ``gaze_noise`` (degrees RMS: how far
the finger and the face miss the target while pointing).
"""

from __future__ import annotations

import math
import re
from collections import deque
from collections.abc import Callable, Container, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType
from typing import Any, TypeGuard

import numpy as np

from ..core.errors import VirbotError
from ..core.files import display, finite_number, line_of, load_toml, scene_dir
from ..core.geometry import Point, Pose, min_jerk, quat_about, quat_look, quat_mul, slerp
from .loader import load_scene
from .model import top_under
from .pointer import PointingHabit, off_by, point_at, seen_middle
from .posture import rest_hand, rest_head_q
from .scene import Scene
from .trajectory import HANDS, Header, PoseRecord, Record, SpeechRecord, Trajectory

TURN_RATE = math.radians(220.0)
"""How fast a head turns, rad/s."""
MAX_STEP_S = 3600.0
"""The longest a story step may last (seconds): longer is a typo, and would take long to act out."""
REACH_M = 1.3
"""How far from the eyes a hand reaches (metres): an arm of about 0.75 m from a shoulder 0.25 m
below and beside the eyes, and a lean forward; the bundled stories reach 1.14 m at most (the
milk at the back of the fridge). Farther is a step the user could not do from where they stand."""
STEP_M = 0.6
"""The farthest a person steps towards a thing just out of reach before reaching for it."""
BODY_M = 0.2
"""Metres: how near furniture a person's body may come (their half-width)."""
DOOR_OPEN_FOR_REACH = math.radians(30.0)
"""A door open less than this still shuts a hand out of the cabinet behind it."""
_ARGS: dict[str, tuple[set[str], set[str]]] = {
    # action: (required, optional) arguments
    "walk": ({"to"}, set()),
    "look": ({"at"}, {"for"}),
    "wait": ({"for"}, set()),
    "say": ({"nbest"}, {"for"}),
    "point": ({"at"}, {"offset", "hand", "for", "nbest"}),
    "grab": ({"object"}, {"hand"}),
    "open": ({"door"}, {"hand", "angle"}),
    "close": ({"door"}, {"hand"}),
    "pour": ({"into"}, {"hand", "for"}),
    "put": ({"on"}, {"at", "hand"}),
    "sit": (set(), set()),
    "stand": (set(), set()),
}


@dataclass(frozen=True)
class Step:
    do: str
    args: Mapping[str, Any]
    line: int | None


@dataclass(frozen=True)
class Story:
    """A storyboard: who acts, where they start, and what they do."""

    name: str
    source: str
    scene: str
    user: str
    start: str
    """The place node the user starts at."""
    seated: bool
    yaw: float | None
    """Radians the body faces at the start (None: the scene's start, or 0)."""
    rate_hz: float
    seed: int
    jitter: float
    """Standard deviation (m) of the noise added to head and hand positions."""
    pointing_noise: float
    """How far a pointing gesture misses: the RMS angle (degrees) between the finger's ray
    and the true direction (each of two axes drawn with sigma = noise / sqrt 2)."""
    gaze_noise: float
    """The same for the head while pointing: how far the face turns from the target."""
    steps: tuple[Step, ...]


def story_path(name_or_path: str | Path, scene: str = "kitchen") -> Path:
    path = Path(name_or_path)
    return path if path.suffix == ".toml" else scene_dir(scene) / "stories" / f"{name_or_path}.toml"


_STORY_KEYS = frozenset({"scene", "user", "start", "yaw", "seated", "rate_hz", "seed", "jitter", "pointing_noise",
                         "gaze_noise", "step"})
"""What a story's file may hold: its header's keys and its [[step]] tables."""


def load_story(name_or_path: str | Path, scene: Scene | None = None) -> Story:
    """Read and check a storyboard; mistakes name the file and the step's line."""
    path = story_path(name_or_path)
    data, lines = load_toml(path)
    where = display(path)

    def fail(msg: str, line: int | None = None) -> VirbotError:
        return VirbotError(msg, where, line)

    unknown = sorted(set(data) - _STORY_KEYS)
    if unknown:  # "rate = 60" for rate_hz would otherwise be dropped without a word
        raise fail(f"unknown key {unknown[0]!r} (a story has {', '.join(sorted(_STORY_KEYS))})",
                   line_of(lines, unknown[0]))
    if not isinstance(data.get("seated", False), bool):
        raise fail("seated must be true or false", line_of(lines, "seated"))
    if scene is None:
        try:  # a scene's name, never a path (scene_dir refuses one): a story is input from anyone
            scene = load_scene(scene_dir(str(data.get("scene", "kitchen"))) / "scene.toml")
        except VirbotError as e:
            raise fail(f"scene: {e}", line_of(lines, "scene")) from None
    user = data.get("user")
    if not _one_of(user, scene.people):
        raise fail(f"user must be one of {', '.join(scene.people)}", line_of(lines, "user"))
    start = data.get("start")
    if not _one_of(start, scene.places):
        raise fail(f"start must be a place of the scene, not {start!r}", line_of(lines, "start"))
    heads = [i for i, text in enumerate(lines, 1) if re.match(r"\s*\[\[\s*step\s*\]\]", text)]
    if not isinstance(data.get("step", []), list):
        raise fail("each step is a [[step]] table (two brackets)", line_of(lines, "step"))
    steps = []
    for i, spec in enumerate(data.get("step", [])):
        line = heads[i] if i < len(heads) else None
        steps.append(_step(spec, line, scene, fail))
    if not steps:
        raise fail("a story needs [[step]] entries")
    for key, least, most in (("rate_hz", 1.0, 1000.0), ("seed", 0.0, math.inf), ("jitter", 0.0, 1.0),
                             ("pointing_noise", 0.0, 90.0), ("gaze_noise", 0.0, 90.0), ("yaw", -math.inf, math.inf)):
        if key in data and not (finite_number(data[key]) and least <= data[key] <= most):
            line = line_of(lines, key)
            raise fail(f"{key} must be a number" + (f" of at least {least:g}" if least > -math.inf else "")
                       + (f" and at most {most:g}" if most < math.inf else ""), line)
    if "seed" in data and not isinstance(data["seed"], int):
        raise fail("seed must be a whole number", line_of(lines, "seed"))
    yaw = data.get("yaw")
    return Story(path.stem, where, scene.name, user, start, bool(data.get("seated", False)),
                 None if yaw is None else math.radians(float(yaw)), float(data.get("rate_hz", 90)),
                 int(data.get("seed", 0)), float(data.get("jitter", 0.0)),
                 float(data.get("pointing_noise", 0.0)), float(data.get("gaze_noise", 0.0)), tuple(steps))


def story_step(spec: Any, line: int | None, scene: Scene, where: str) -> Step:
    """One step (a [[step]] table's keys), its action and arguments checked against the
    scene; a mistake is a VirbotError naming ``where`` and ``line``."""
    return _step(spec, line, scene, lambda msg, at: VirbotError(msg, where, at))


def act(u: UserSim, do: str, args: Mapping[str, Any]) -> None:
    """Act one checked step out (:func:`story_step`)."""
    _ACTIONS[do](u, args)


def _step(spec: Any, line: int | None, scene: Scene, fail: Callable[[str, int | None], VirbotError]) -> Step:
    """One [[step]] table, its action and arguments checked against the scene."""
    if not isinstance(spec, dict) or not _one_of(spec.get("do"), _ARGS):
        raise fail(f"each step needs do = one of {', '.join(_ARGS)}", line)
    do = spec["do"]
    required, optional = _ARGS[do]
    args = {k: v for k, v in spec.items() if k != "do"}
    if set(args) - required - optional:
        raise fail(f"{do}: unknown argument {sorted(set(args) - required - optional)[0]!r}", line)
    if required - set(args):
        raise fail(f"{do}: missing argument {sorted(required - set(args))[0]!r}", line)
    if args.get("hand", "right") not in HANDS:
        raise fail(f"{do}: hand is left or right", line)
    for key, known in (("to", scene.places), ("object", scene.objects), ("into", scene.objects),
                       ("on", scene.furniture), ("door", {n for n, f in scene.furniture.items() if f.kind.door})):
        if key in args and not _one_of(args[key], known):
            raise fail(f"{do}: unknown {key} {args[key]!r}", line)
    if "at" in args and do in ("look", "point") and not (isinstance(args["at"], str)
                                                         and _known_target(scene, args["at"])) \
            and not (do == "point" and _numbers(args["at"], 3)):
        raise fail(f"{do}: unknown target {args['at']!r} (a name, or for point a list of 3 numbers)", line)
    key, size = {"put": ("at", 2), "point": ("offset", 3)}.get(do, ("", 0))
    if key in args and not _numbers(args[key], size):
        raise fail(f"{do}: {key} must be a list of {size} numbers", line)
    for key, most in (("for", MAX_STEP_S), ("angle", 360.0)):
        if key in args and not (finite_number(args[key]) and 0 < args[key] <= most):
            raise fail(f"{do}: {key} must be a positive number up to {most:g}", line)
    if "nbest" in args and not (isinstance(args["nbest"], list) and args["nbest"] and all(
            isinstance(h, list) and len(h) == 2 and isinstance(h[0], str) and h[0].strip() and finite_number(h[1])
            for h in args["nbest"])):
        raise fail(f"{do}: nbest must be a list of [\"words\", score] pairs", line)
    return Step(do, MappingProxyType(args), line)


def _one_of(v: object, known: Container[str]) -> TypeGuard[str]:
    """``v`` is a name (a string) among ``known`` (a list in a TOML file is not a name)."""
    return isinstance(v, str) and v in known


def _numbers(v: object, n: int) -> bool:
    return isinstance(v, list) and len(v) == n and all(finite_number(x) for x in v)


def _known_target(scene: Scene, name: object) -> bool:
    return (name in scene.objects or name in scene.furniture or name in scene.places or name == "robot"
            or (name in scene.people and name in scene.start))


class UserSim:
    """Acts a user out frame by frame; each action appends records."""

    def __init__(self, scene: Scene, user: str, start: str, rate_hz: float = 90.0, seed: int = 0,
                 jitter: float = 0.0, pointing_noise: float = 0.0, seated: bool = False,
                 yaw: float | None = None, xy: Sequence[float] | None = None, gaze_noise: float = 0.0,
                 habit: PointingHabit | None = None) -> None:
        """``start`` is the place node walks begin from; ``xy`` puts the user elsewhere
        near it (metres), as benchmarks do. ``habit`` is how the user points (by default
        an ideal pointer missing by ``pointing_noise`` degrees RMS)."""
        self.scene = scene
        self.user = user
        self.person = scene.people[user]
        self.dt = 1.0 / rate_hz
        self.rate_hz = rate_hz
        self.rng = np.random.default_rng(seed)
        self.jitter = jitter
        self.habit = habit or PointingHabit(jitter=math.radians(pointing_noise))
        self.gaze_noise = math.radians(gaze_noise)
        self._lag: deque[dict[str, Pose]] = deque(maxlen=round(self.habit.latency * rate_hz) + 1)
        self.records: list[Record] = []
        self.frame = 0
        self.place = start
        self.xy = np.array(xy if xy is not None else scene.places[start].xy, dtype=float)
        st = scene.start.get(user)
        self.yaw = yaw if yaw is not None else (st.yaw if st and st.at == start else 0.0)
        self.seated = seated
        self.eye = self.person.eye_height - (scene.avatar.seated_drop if seated else 0.0)
        self.bob = 0.0
        self.swing = 0.0
        self.gaze: np.ndarray | None = None
        self.head_q = self._forward_q()
        self.grips = {h: 0.0 for h in HANDS}
        self.held: dict[str, tuple[str, Pose]] = {}
        self.objects = {n: o.pose for n, o in scene.objects.items()}
        self.inside = {n: o.support for n, o in scene.objects.items()
                       if o.inside and scene.furniture[o.support].kind.door is not None}
        """Objects in a cabinet with a door -> the cabinet (a hand must get past the door)."""
        self.doors = {n: 0.0 for n, f in scene.furniture.items() if f.kind.door}
        self.hands = {h: self._rest(h) for h in HANDS}

    @property
    def t(self) -> float:
        return self.frame * self.dt

    # ------------------------------------------------------------------ frames

    def head(self) -> np.ndarray:
        return np.array((self.xy[0], self.xy[1], self.eye + self.bob))

    def _forward(self) -> np.ndarray:
        return np.array((math.cos(self.yaw), math.sin(self.yaw), 0.0))

    def _forward_q(self) -> tuple[float, float, float, float]:
        return rest_head_q(self.yaw)

    def _rest(self, hand: str) -> Pose:
        """Where a hand hangs: at the side (swinging when walking), on the lap, or carrying."""
        return rest_hand(self.head(), self.yaw, hand, carrying=hand in self.held, seated=self.seated, swing=self.swing)

    def _tick(self, hands: Mapping[str, Pose] | None = None) -> None:
        """Turn the head a little towards its goal, place the hands, and record a frame."""
        want = quat_look(self.gaze - self.head()) if self.gaze is not None else self._forward_q()
        gap = 2 * math.acos(min(1.0, abs(float(np.dot(self.head_q, want)))))
        step = TURN_RATE * self.dt
        self.head_q = want if gap <= step else slerp(self.head_q, want, step / gap)
        for h in HANDS:
            self.hands[h] = (hands or {}).get(h) or self._rest(h)
            if h in self.held:
                name, offset = self.held[h]
                self.objects[name] = self.hands[h] * offset
        self._lag.append(dict(self.hands))
        tracked = self._lag[0]  # the hand tracker lags (``PointingHabit.latency``)
        self.records.append(PoseRecord(self.t, self._noisy(Pose.of(self.head(), self.head_q)),
                                       {h: self._tracked(tracked[h]) for h in HANDS}, dict(self.grips)))
        self.frame += 1

    def _noisy(self, p: Pose) -> Pose:
        if not self.jitter:
            return p
        return Pose.of(np.array(p.p) + self.rng.normal(0.0, self.jitter, 3), p.q)

    def _tracked(self, p: Pose) -> Pose:
        p = self._noisy(p)
        if not self.habit.tip_noise:
            return p
        return Pose.of(np.array(p.p) + self.rng.normal(0.0, self.habit.tip_noise / math.sqrt(3.0), 3), p.q)

    def _during(self, seconds: float, update: Callable[[float], Mapping[str, Pose] | None]) -> None:
        """Run ``update(s)`` for s from just above 0 to 1 over ``seconds``, a frame each."""
        n = max(1, round(seconds / self.dt))
        for i in range(1, n + 1):
            self._tick(update(i / n))

    def _move_hand(self, hand: str, goal: Pose, seconds: float) -> None:
        start = self.hands[hand]

        def update(s: float) -> dict[str, Pose]:
            m = min_jerk(s)
            return {hand: Pose.of(np.array(start.p) + m * (np.array(goal.p) - start.p), slerp(start.q, goal.q, m))}
        self._during(seconds, update)

    def _grip(self, hand: str, value: float, seconds: float = 0.25) -> None:
        start, pose = self.grips[hand], self.hands[hand]

        def update(s: float) -> dict[str, Pose]:
            self.grips[hand] = round(start + (value - start) * s, 3)
            return {hand: pose}
        self._during(seconds, update)

    def _hold(self, hand: str, seconds: float) -> None:
        pose = self.hands[hand]
        self._during(seconds, lambda s: {hand: pose})

    def target(self, name: str) -> np.ndarray:
        """The point one looks or points at on a thing."""
        if name in self.objects:
            return np.array(self.objects[name].p)
        if name in self.scene.people and name in self.scene.start:
            return self.scene.figure_pose(name).transform(self.scene.chest(name))
        if name == "robot":
            xy = self.scene.places[self.scene.start["robot"].at].xy
            return np.array((*xy, 1.0))
        if name in self.scene.furniture:
            return self.scene.aim_point(name)
        return np.array((*self.scene.places[name].xy, 0.9))

    def aim(self, name: str) -> np.ndarray:
        """The point one points at to show a thing from where one stands: an object's or
        person's middle, the middle of what one sees of a furniture item (``seen_middle``)."""
        if name not in self.scene.furniture:
            return self.target(name)
        return seen_middle(self.scene, name, self.head())

    # ------------------------------------------------------------------ actions

    def wait(self, seconds: float) -> None:
        self._during(seconds, lambda s: None)

    def look(self, at: str, seconds: float = 1.0) -> None:
        self.gaze = self.target(at)
        self.wait(seconds)

    def say(self, nbest: Sequence[Sequence[Any]], seconds: float | None = None) -> None:
        seconds = seconds if seconds is not None else speaking_s(str(nbest[0][0]) if nbest else "word")
        self._record_speech(nbest, seconds)
        self.wait(seconds)

    def _record_speech(self, nbest: Sequence[Sequence[Any]], seconds: float) -> None:
        """Words said from now for ``seconds``: the record carries both ends, as a
        recogniser's end pointing gives them."""
        self.records.append(SpeechRecord(self.t, tuple((str(s), float(p)) for s, p in nbest),
                                         end=round(self.t + seconds, 4)))

    def turn_to(self, point: Sequence[float], seconds: float = 0.6) -> None:
        goal = math.atan2(point[1] - self.xy[1], point[0] - self.xy[0])
        start = self.yaw
        delta = (goal - start + math.pi) % (2 * math.pi) - math.pi

        def update(s: float) -> None:
            self.yaw = start + delta * min_jerk(s)
        self._during(seconds, update)

    def walk(self, to: str) -> None:
        if self.seated:
            self.stand()
        names = self.scene.path(self.place, to)
        pts = [self.xy.copy()] + [np.array(self.scene.places[n].xy) for n in names[1:]]
        seg = [float(np.linalg.norm(b - a)) for a, b in zip(pts, pts[1:])]
        length = sum(seg)
        self.gaze = None
        if length > 1e-6:
            v = self.person.speed
            ramp = min(0.6, length / v)
            total = length / v + ramp
            start_swing = self.t

            def dist(t: float) -> float:
                if t < ramp:
                    return 0.5 * v / ramp * t * t
                if t > total - ramp:
                    r = total - t
                    return length - 0.5 * v / ramp * r * r
                return 0.5 * v * ramp + v * (t - ramp)

            def at(d: float) -> np.ndarray:
                for a, b, s in zip(pts, pts[1:], seg):
                    if d <= s or s == seg[-1]:
                        return a + (b - a) * (min(d, s) / s if s else 0.0)
                    d -= s
                return pts[-1]

            def update(s: float) -> None:
                t = s * total
                d = dist(t)
                prev = self.xy.copy()
                self.xy = at(d)
                ahead = at(min(length, d + 0.35)) - self.xy
                if np.linalg.norm(ahead) > 1e-3:
                    goal = math.atan2(ahead[1], ahead[0])
                    delta = (goal - self.yaw + math.pi) % (2 * math.pi) - math.pi
                    self.yaw += max(-TURN_RATE * self.dt, min(TURN_RATE * self.dt, delta))
                speed = float(np.linalg.norm(self.xy - prev)) / self.dt
                phase = 2 * math.pi * 0.9 * (self.t - start_swing)
                self.bob = 0.015 * (speed / v) * math.sin(2 * phase)
                self.swing = 0.12 * (speed / v) * math.sin(phase)
            self._during(total, update)
        self.bob = self.swing = 0.0
        self.place = to
        stop = self.scene.places[to].stop
        if stop:
            box = self.scene.boxes[stop]
            self.turn_to(((box.lo[0] + box.hi[0]) / 2, (box.lo[1] + box.hi[1]) / 2))
        self.wait(0.2)

    def sit(self) -> None:
        self._change_height(self.person.eye_height - self.scene.avatar.seated_drop, True)

    def stand(self) -> None:
        self._change_height(self.person.eye_height, False)

    def _change_height(self, eye: float, seated: bool) -> None:
        start = self.eye

        def update(s: float) -> None:
            self.eye = start + (eye - start) * min_jerk(s)
        self.seated = seated
        self._during(1.0, update)

    def point(self, at: str | Sequence[float], offset: Sequence[float] = (0, 0, 0), hand: str = "right",
              seconds: float = 1.5, nbest: Sequence[Sequence[Any]] | None = None) -> None:
        """Point with the arm out, as the user's :class:`PointingHabit` says, at a thing or
        at a point of the house."""
        goal = (self.aim(at) if isinstance(at, str) else np.asarray(at, dtype=float)) + np.asarray(offset, dtype=float)
        self.gaze = goal
        self.turn_to(goal, 0.4)
        head = self.head()
        rest = Pose.of(head, self._forward_q()).axis(0)
        g = point_at(self.habit, head, self.yaw, 1.0 if hand == "left" else -1.0, goal, rest, self.rng)
        self.gaze = head + off_by(g.face, self.gaze_noise, self.rng) * float(np.linalg.norm(goal - head))
        self._move_hand(hand, g.hand, 0.6)
        if nbest:
            self._hold(hand, 0.2)
            seconds = max(seconds - 0.2, 0.35 * len(str(nbest[0][0]).split()))
            self._record_speech(nbest, speaking_s(str(nbest[0][0])))
        self._hold(hand, seconds)
        self._move_hand(hand, self._rest(hand), 0.5)
        self.gaze = None

    def reachable(self, what: str, point: Point) -> None:
        """Refuse a step whose hand would go where the user cannot reach from where they
        stand: another room, or farther than :data:`REACH_M`."""
        here, there = self.scene.room_at(*self.xy), self.scene.room_at(point[0], point[1])
        if here != there:
            raise VirbotError(f"the {what} is in the {there or 'world outside the house'}, the user in the "
                              f"{here or 'world outside the house'} (walk there first)")
        far = float(np.linalg.norm(np.asarray(point, dtype=float) - self.head()))
        if far > REACH_M and self._step_towards(point):
            far = float(np.linalg.norm(np.asarray(point, dtype=float) - self.head()))
        if far > REACH_M:
            raise VirbotError(f"the {what} is {far:.2f} m from the user's eyes, out of reach (at most {REACH_M:g} m: "
                              f"walk nearer first)")

    def _step_towards(self, point: Point) -> bool:
        """A thing a little out of reach: the person steps up to it first (at most
        :data:`STEP_M`), when the floor on the way is free; whether they did."""
        p = np.asarray(point, dtype=float)
        rise = float(self.head()[2] - p[2])
        within = REACH_M - 0.1
        if abs(rise) >= within:
            return False
        away = p[:2] - self.xy
        dist = float(np.linalg.norm(away))
        step = dist - math.sqrt(within ** 2 - rise ** 2)
        if step <= 0.0 or step > STEP_M:
            return False
        start, goal = self.xy.copy(), self.xy + away / dist * step
        on_the_way = (start + (goal - start) * k for k in np.linspace(0.0, 1.0, 9))
        boxes = self.scene.boxes.values()
        if any(b.contains((float(q[0]), float(q[1]), 1.0), BODY_M) for q in on_the_way for b in boxes):
            return False
        self.turn_to((float(p[0]), float(p[1])), 0.3)

        def update(s: float) -> None:
            self.xy = start + (goal - start) * min_jerk(s)
        self._during(0.3 + step / self.person.speed, update)
        return True

    def grab(self, obj: str, hand: str = "right") -> None:
        if hand in self.held:
            raise VirbotError(f"the {hand} hand already holds the {self.held[hand][0]}")
        other = next((h for h, (name, _) in self.held.items() if name == obj), None)
        if other is not None:
            raise VirbotError(f"the {other} hand holds the {obj} already")
        cabinet = self.inside.get(obj)
        if cabinet is not None and self.doors[cabinet] < DOOR_OPEN_FOR_REACH:
            raise VirbotError(f"the {obj} is in the {cabinet}, whose door is shut (open it first)")
        p = np.array(self.objects[obj].p)
        self.reachable(obj, p)
        self.inside.pop(obj, None)
        self.gaze = p
        d = p - self.head()
        goal = Pose.of(p, quat_look((d[0], d[1], 0.0)))
        self._move_hand(hand, goal, 0.9)
        self._grip(hand, 0.9)
        self.held[hand] = (obj, goal.inverse() * self.objects[obj])
        self._hold(hand, 0.15)
        self._move_hand(hand, self._rest(hand), 0.7)
        self.gaze = None

    def open(self, door: str, hand: str = "right", angle: float | None = None) -> None:
        self._swing(door, hand, math.radians(angle) if angle is not None else
                    0.9 * self.scene.furniture[door].kind.door.max_angle)  # type: ignore[union-attr]

    def close(self, door: str, hand: str = "right") -> None:
        self._swing(door, hand, 0.0)

    def _swing(self, door: str, hand: str, goal: float) -> None:
        """Hand to the handle, grip, pull (or push) it round the hinge, let go."""
        if hand in self.held:
            raise VirbotError(f"the {hand} hand holds the {self.held[hand][0]}: it cannot take the handle")
        f = self.scene.furniture[door]
        a0 = self.doors[door]
        handle = f.handle_point(a0)
        self.reachable(f"{door}'s handle", handle)
        self.gaze = handle
        q = quat_look(((handle - self.head())[0], (handle - self.head())[1], 0.0))
        self._move_hand(hand, Pose.of(handle, q), 0.9)
        self._grip(hand, 0.9)

        def update(s: float) -> dict[str, Pose]:
            a = a0 + (goal - a0) * min_jerk(s)
            self.doors[door] = a
            self.gaze = f.handle_point(a)
            return {hand: Pose.of(f.handle_point(a), quat_mul(f.door_pose(a).q, quat_about((0, 0, 1), -math.pi / 2)))}
        self._during(1.4, update)
        self._grip(hand, 0.0, 0.2)
        self._move_hand(hand, self._rest(hand), 0.6)
        self.gaze = None

    def pour(self, into: str, hand: str = "right", seconds: float = 1.5) -> None:
        """Tip the held container over another so its top is just above the other's rim."""
        if hand not in self.held:
            raise VirbotError(f"pour: the {hand} hand holds nothing")
        name, offset = self.held[hand]
        kind = self.scene.objects[name].kind
        other = self.objects[into]
        if into in (name for name, _ in self.held.values()):
            raise VirbotError(f"pour: the user holds the {into}")
        self.reachable(into, other.p)
        rim = np.array(other.p) + (0, 0, self.scene.objects[into].kind.size[2] / 2 + 0.06)
        self.gaze = rim
        upright = self.hands[hand].q
        tipped = quat_mul(upright, quat_about((1, 0, 0), math.radians(-115.0)))
        top = np.array(offset.p) + Pose.of((0, 0, 0), offset.q).rotate((0, 0, kind.size[2] / 2))
        tip_at = rim - Pose.of((0, 0, 0), tipped).rotate(top)
        above = Pose.of(rim - Pose.of((0, 0, 0), upright).rotate(top) + (0, 0, 0.06), upright)
        self._move_hand(hand, above, 1.0)
        self._move_hand(hand, Pose.of(tip_at, tipped), 0.7)
        self._hold(hand, seconds)
        self._move_hand(hand, above, 0.6)
        self.gaze = None

    def put(self, on: str, at: Sequence[float] | None = None, hand: str = "right") -> None:
        """Set the held object down upright on a furniture item, then let go."""
        if hand not in self.held:
            raise VirbotError(f"put: the {hand} hand holds nothing")
        name, offset = self.held[hand]
        f = self.scene.furniture[on]
        if at is None:
            box = self.scene.boxes[on]
            at = ((box.lo[0] + box.hi[0]) / 2, (box.lo[1] + box.hi[1]) / 2)
        z = top_under(f, (float(at[0]), float(at[1])))
        if z is None:
            raise VirbotError(f"put: {list(at)} is not over the {on}")
        centre = np.array((at[0], at[1], z + self.scene.objects[name].kind.size[2] / 2 + 0.01))
        self.reachable(f"spot on the {on}", centre)
        self.gaze = centre
        q = self.hands[hand].q
        goal = Pose.of(centre - Pose.of((0, 0, 0), q).rotate(offset.p), q)
        self._move_hand(hand, goal, 1.0)
        self._grip(hand, 0.0, 0.2)
        del self.held[hand]
        self._hold(hand, 0.3)
        self._move_hand(hand, self._rest(hand), 0.6)
        self.gaze = None

    def trajectory(self, **extra: Any) -> Trajectory:
        header = Header(self.scene.name, self.user, self.rate_hz, MappingProxyType(dict(extra)))
        return Trajectory(header, tuple(self.records))


def speaking_s(words: str) -> float:
    """How long saying ``words`` takes, seconds: a breath and about three words a second."""
    return 0.3 + 0.35 * len(words.split())


def simulate(story: Story, scene: Scene | None = None) -> Trajectory:
    """The trajectory a story gives (the same story and seed give the same bytes)."""
    scene = scene or load_scene(story.scene)
    u = UserSim(scene, story.user, story.start, story.rate_hz, story.seed, story.jitter,
                story.pointing_noise, story.seated, story.yaw, gaze_noise=story.gaze_noise)
    for step in story.steps:
        try:
            _ACTIONS[step.do](u, step.args)
        except VirbotError as e:
            raise VirbotError(f"{step.do}: {e.message}", story.source, step.line) from None
    u.wait(0.5)
    return u.trajectory(story=story.name, seed=story.seed)


_ACTIONS: dict[str, Callable[[UserSim, Mapping[str, Any]], None]] = {
    "walk": lambda u, a: u.walk(a["to"]),
    "look": lambda u, a: u.look(a["at"], a.get("for", 1.0)),
    "wait": lambda u, a: u.wait(a["for"]),
    "say": lambda u, a: u.say(a["nbest"], a.get("for")),
    "point": lambda u, a: u.point(a["at"], a.get("offset", (0, 0, 0)), a.get("hand", "right"), a.get("for", 1.5),
                                  a.get("nbest")),
    "grab": lambda u, a: u.grab(a["object"], a.get("hand", "right")),
    "open": lambda u, a: u.open(a["door"], a.get("hand", "right"), a.get("angle")),
    "close": lambda u, a: u.close(a["door"], a.get("hand", "right")),
    "pour": lambda u, a: u.pour(a["into"], a.get("hand", "right"), a.get("for", 1.5)),
    "put": lambda u, a: u.put(a["on"], a.get("at"), a.get("hand", "right")),
    "sit": lambda u, a: u.sit(),
    "stand": lambda u, a: u.stand(),
}
"""What each storyboard action does (its arguments are checked by :func:`load_story`)."""
