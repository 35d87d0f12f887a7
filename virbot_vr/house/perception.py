"""Percepts from the simulation's state, as CDs (the paper's section 5 virtual kitchen).

Each frame perception reads the SAPIEN state after the step and reports, once each:

- PTRANS of the user between rooms and to a furniture stop, from the head position;
- ATTEND when a hand points (arm out, finger roughly along the eye-hand line, held still)
  and the likeliest thing it shows stays the same for a dwell. The ray is the line from the
  eyes to the fingertip (people sight along it), steadied over the hold, with the face's
  direction when it looks where the hand points. SAPIEN's raycast on the live geometry finds
  what the ray meets; pointing is rough (several degrees), so every thing in sight within a
  cone is a candidate, weighed by its angle from the ray (``_candidates``). The ATTEND names
  the likeliest and carries them all: fusion picks by the role the command's slot needs and
  asks when two are close;
- GRASP when a hand closes on an object, PTRANS from the hands to where it comes to rest;
- MOVE of a hand to a handle, PROPEL when a held door turns;
- PTRANS of what a tipped container holds into the container under its top (milk to glass).

Speech records become ``speech`` events carrying their N-best list. Nothing here is random:
the same trajectory gives the same events.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

from ..core.cd import CD, NIL
from ..core.events import Event
from ..core.geometry import angles_from, unit
from ..core.vocabulary import Vocabulary
from .model import PerceptionParams
from .scene import Scene
from .sim import Hit, Sim, SimState
from .trajectory import HANDS, SpeechRecord

POINTING_OBJECT = "hand"
"""The OBJECT of a pointing ATTEND, as the lexicon's pointing verbs write it."""


HIT_ON = 0.05
"""Metres: a ray's hit this near a furniture item's box meets something on it, or it (a
person hit anywhere above it sits or lies on it)."""
BEYOND = 0.5
"""Metres: a thing farther than this past where the ray meets the house is not pointed at."""


WORDS_PER_S = 2.5
"""The speaking rate (150 words a minute, conversational English) that dates the end of words
whose record gives only their start."""


def speech_event(record: SpeechRecord) -> Event:
    """A speech record as an event: ``3.20 speech "robot bring the mail" 0.61 | ...``, its
    data saying when the words ended (the record's end, else estimated from the words)."""
    text = " | ".join(f'"{s}" {p:.2f}' for s, p in record.nbest) or f"audio {record.audio}"
    data: dict[str, object] = {"nbest": [[s, p] for s, p in record.nbest], "end": words_end(record)}
    if record.audio:
        data["audio"] = record.audio
    return Event(record.t, "speech", None, text, data)


def words_end(record: SpeechRecord) -> float:
    """When the words of ``record`` ended: as recorded, else at :data:`WORDS_PER_S` from the
    start (the longest hypothesis: the words heard took at least that long)."""
    if record.end is not None:
        return record.end
    words = max((len(s.split()) for s, _ in record.nbest), default=1)
    return round(record.t + words / WORDS_PER_S, 4)


@dataclass
class _Dwell:
    """A value that must hold for a while before it counts."""

    value: str = ""
    since: float = 0.0

    def update(self, value: str, t: float) -> float:
        """How long ``value`` has held by ``t``."""
        if value != self.value:
            self.value, self.since = value, t
        return t - self.since


@dataclass
class _Hand:
    trail: deque = field(default_factory=deque)
    aim: _Dwell = field(default_factory=_Dwell)
    attended: str = ""
    idle_since: float | None = None
    holding: str = ""
    handle_near: str = ""
    door: str = ""
    door_start: float = 0.0
    propelled: bool = False
    pour: _Dwell = field(default_factory=_Dwell)
    poured: str = ""


def pointing_ray(eye_hand: np.ndarray, finger: np.ndarray, face: np.ndarray, p: PerceptionParams) -> np.ndarray:
    """The direction a gesture points: the line from the eyes to the fingertip (people sight
    along it), the finger's own direction a share of it (``finger_weight``), and the face's
    mixed in when it looks where the hand points (``gaze_weight``)."""
    ray = unit((1.0 - p.finger_weight) * eye_hand + p.finger_weight * finger)
    if float(np.dot(face, ray)) < math.cos(p.gaze_cone):
        return ray
    return unit((1.0 - p.gaze_weight) * ray + p.gaze_weight * face)


def in_sight(sim: Sim, eye: np.ndarray, name: str, point: np.ndarray, furniture: bool) -> bool:
    """Whether the user at ``eye`` sees ``name`` at ``point``: a ray there meets it (for
    furniture, any part of it near the point)."""
    seen = sim.raycast(eye, point - eye, float(np.linalg.norm(point - eye)) + 0.5)
    return seen is not None and (seen.thing == name or (furniture and
                                                        float(np.linalg.norm(np.subtract(seen.point, point))) < 0.15))


class Perceiver:
    """Turns each simulated frame into percept events for one user."""

    def __init__(self, scene: Scene, vocabulary: Vocabulary, sim: Sim, user: str, rate_hz: float) -> None:
        self.scene = scene
        self.vocab = vocabulary
        self.sim = sim
        self.user = user
        self.hands_atom = vocabulary[user].hands if user in vocabulary else f"{user}-hands"
        self.p = scene.perception
        self.window = max(1, round(self.p.point_window * rate_hz))
        stops = [pl for pl in scene.places.values() if pl.stop]
        self.stop_names = [pl.stop for pl in stops]
        self.stop_xy = np.array([pl.xy for pl in stops])
        self.stop_r2 = np.array([pl.radius ** 2 for pl in stops])
        self.furniture_names = list(scene.furniture)
        boxes = [scene.boxes[n] for n in self.furniture_names]
        self.furniture_centres = np.array([(np.array(b.lo) + b.hi) / 2 for b in boxes])
        self.furniture_radii = np.array([np.linalg.norm(np.subtract(b.hi, b.lo)) / 2 for b in boxes])
        self.part_lo = [np.array([b.lo for b in scene.part_boxes[n]], dtype=float) for n in self.furniture_names]
        self.part_hi = [np.array([b.hi for b in scene.part_boxes[n]], dtype=float) for n in self.furniture_names]
        self.cabinets = [(n, f.pose.p[:2]) for n, f in scene.furniture.items() if f.kind.door]
        self.rooms = frozenset(r.name for r in scene.rooms)
        self.containers = [n for n in scene.objects if vocabulary.in_category(n, "container")]
        self.room = ""
        self.place = ""
        self.at_stop = ""
        self.room_dwell = _Dwell()
        self.stop_dwell = _Dwell()
        self.hands = {h: _Hand() for h in HANDS}
        self.settling: list[tuple[str, float]] = []
        self.started = False

    def _cd(self, t: float, cd: CD, **data: object) -> Event:
        return Event(t, "perception", cd, "", dict(data))

    def step(self, s: SimState) -> list[Event]:
        out: list[Event] = []
        self._whereabouts(s, out)
        for h in HANDS:
            self._hand(h, s, out)
        self._settle(s, out)
        return out

    # ------------------------------------------------------------------ the user's place

    def _whereabouts(self, s: SimState, out: list[Event]) -> None:
        x, y = s.head.p[0], s.head.p[1]
        room = self.scene.room_at(x, y)
        d2 = ((self.stop_xy - (x, y)) ** 2).sum(axis=1)
        i = int(np.argmin(d2))
        stop = self.stop_names[i] if d2[i] <= self.stop_r2[i] else ""
        if not self.started:
            self.started = True
            self.room, self.at_stop = room, stop
            self.place = stop or room
            self.room_dwell.update(room, s.t)
            self.stop_dwell.update(stop, s.t)
            return
        if room and room != self.room and self.room_dwell.update(room, s.t) >= self.p.room_dwell:
            out.append(self._cd(s.t, CD.of("PTRANS", actor=self.user, object=self.user, from_=self.room or NIL,
                                           to=room)))
            self.room = self.place = room
        elif room == self.room:
            self.room_dwell.update(room, s.t)
        held = self.stop_dwell.update(stop, s.t)
        if stop != self.at_stop and (not stop or held >= self.p.stop_dwell):
            if stop:
                origin = self.place if self.place != stop else self.room
                out.append(self._cd(s.t, CD.of("PTRANS", actor=self.user, object=self.user, from_=origin, to=stop)))
                self.place = stop
            self.at_stop = stop

    # ------------------------------------------------------------------ hands

    def _hand(self, h: str, s: SimState, out: list[Event]) -> None:
        st = self.hands[h]
        hand = s.hands[h]
        st.trail.append(hand.p)
        if len(st.trail) > self.window + 1:
            st.trail.popleft()
        held = s.held.get(h, "")
        if held != st.holding:
            if held:
                where = self.scene.support_at(self.sim.object_pose(held).p)
                out.append(self._cd(s.t, CD.of("GRASP", actor=self.user, object=held, from_=where, to=self.hands_atom)))
            if st.holding:
                self.settling.append((st.holding, s.t))
            st.holding, st.poured = held, ""
        self._handles(h, st, s, out)
        if held and self.scene.objects[held].kind.pours:
            self._pour(held, st, s, out)
        if not held and h not in s.handles:
            self._point(h, st, s, out)
        else:
            st.aim.update("", s.t)

    def _handles(self, h: str, st: _Hand, s: SimState, out: list[Event]) -> None:
        hand = s.hands[h].p
        near = ""
        for cab, xy in self.cabinets:
            if (hand[0] - xy[0]) ** 2 + (hand[1] - xy[1]) ** 2 < 2.0 and \
                    math.dist(self.sim.handle_position(cab), hand) < self.p.handle_near:
                near = cab
        if near and near != st.handle_near:
            out.append(self._cd(s.t, CD.of("MOVE", actor=self.user, object=self.hands_atom, to=f"{near}-handle")))
            st.handle_near = near
        elif not near and st.handle_near and \
                math.dist(self.sim.handle_position(st.handle_near), hand) > 2.5 * self.p.handle_near:
            st.handle_near = ""
        door = s.handles.get(h, "")
        if door != st.door:
            st.door, st.door_start, st.propelled = door, s.doors.get(door, 0.0), False
        if door and not st.propelled and abs(s.doors[door] - st.door_start) >= self.p.door_moved:
            st.propelled = True
            opening = s.doors[door] > st.door_start
            state = CD.of("STATE", object=door, value="open" if opening else "closed")
            out.append(self._cd(s.t, CD.of("PROPEL", actor=self.user, object=door, from_=self.hands_atom,
                                           result=state), door="opens" if opening else "closes"))

    def _pour(self, held: str, st: _Hand, s: SimState, out: list[Event]) -> None:
        pose = self.sim.object_pose(held)
        up = pose.axis(2)
        into = ""
        if math.acos(max(-1.0, min(1.0, float(up[2])))) >= self.p.pour_tilt:
            top = pose.transform((0, 0, self.scene.objects[held].kind.size[2] / 2))
            for c in self.containers:
                if c == held:
                    continue
                cp = self.sim.object_pose(c)
                kind = self.scene.objects[c].kind
                rim = cp.p[2] + kind.size[2] / 2
                if (math.hypot(top[0] - cp.p[0], top[1] - cp.p[1]) <= kind.size[0] / 2 + self.p.pour_reach
                        and 0.0 <= top[2] - rim <= 0.3):
                    into = c
                    break
        if st.pour.update(into, s.t) >= self.p.pour_dwell and into and into != st.poured:
            st.poured = into
            out.append(self._cd(s.t, CD.of("PTRANS", actor=self.user, object=held, from_=held, to=into)))

    def _point(self, h: str, st: _Hand, s: SimState, out: list[Event]) -> None:
        candidates, hit = self._aim(h, st, s)
        if not candidates:
            if st.idle_since is None:
                st.idle_since = s.t
            if s.t - st.idle_since > self.p.point_dwell:
                st.attended = ""
            st.aim.update("", s.t)
            return
        st.idle_since = None
        target = candidates[0][0]
        if st.aim.update(target, s.t) >= self.p.point_dwell and target != st.attended:
            st.attended = target
            assert hit is not None
            out.append(self._cd(s.t, CD.of("ATTEND", actor=self.user, object=POINTING_OBJECT, to=target),
                                hit=[round(v, 2) for v in hit.point], hand=h,
                                candidates=[[n, w] for n, w in candidates]))

    def _aim(self, h: str, st: _Hand, s: SimState) -> tuple[tuple[tuple[str, float], ...], Hit | None]:
        """What the hand may be pointing at now, likeliest first (none when it is not
        pointing), and where the ray meets the house."""
        hand, head = s.hands[h], s.head
        # The cheap tests first (on tuples): most frames point at nothing.
        if len(st.trail) <= self.window:
            return (), None
        reach = math.dist(hand.p, head.p)
        if reach < self.p.point_min_arm or (hand.p[2] - head.p[2]) / reach < -math.sin(self.p.point_max_down):
            return (), None
        if math.dist(st.trail[-1], st.trail[0]) / self.p.point_window > self.p.point_steady:
            return (), None
        tip = np.mean(st.trail, axis=0)  # the hand held still: its mean steadies the tracker's noise
        eye = np.asarray(head.position)
        eye_hand = unit(tip - eye)
        finger = hand.axis(0)
        if float(np.dot(finger, eye_hand)) < math.cos(self.p.point_finger):
            return (), None
        ray = pointing_ray(eye_hand, finger, head.axis(0), self.p)
        hit = self.sim.raycast(tip, ray)
        if hit is None or hit.distance < self.p.point_reach:
            return (), None
        return self._candidates(eye, ray, hit, s), hit

    def _candidates(self, eye: np.ndarray, ray: np.ndarray, hit: Hit, s: SimState) -> tuple[tuple[str, float], ...]:
        """Each thing the user may mean, with its likelihood given the ray: a Gaussian in
        the angle from the ray to the thing (``point_sigma``; an object's or person's
        middle, the nearest point of a furniture item, nothing for what the ray meets), for
        the things in sight within the cone. Fusion weighs them by the role the command's
        slot needs, and asks when two are close."""
        held = set(s.held.values())
        objects = [n for n in self.scene.objects if n not in held]
        people = self.sim.people_present()
        hit_name = self._name(hit, ray)
        names = objects + list(people)
        points = np.array([self.sim.object_pose(n).position for n in objects] + list(people.values()),
                          dtype=float).reshape(-1, 3)
        near = self._furniture_near(eye, ray)
        names += [self.furniture_names[i] for i in near]
        if len(near):  # no furniture near the ray (pointing at open floor, or up): objects and people alone
            points = np.vstack([points, [self._nearest_part(i, eye, ray) for i in near]])
        angles = angles_from(eye, points, ray) if len(points) else np.empty(0)
        cone = self.p.point_cone
        found: dict[str, float] = {hit_name: 0.0} if hit_name else {}
        where = np.asarray(hit.point)
        # What the ray meets on a furniture item (a cup on the table, a man on the sofa) is on it.
        for i in near:
            inside = (self.part_lo[i] - HIT_ON <= where) & (where <= self.part_hi[i] + HIT_ON)
            if hit_name in people:
                inside[:, 2] = True  # sitting or lying on it
            if np.any(np.all(inside, axis=1)):
                found.setdefault(self.furniture_names[i], 0.0)
        # A thing well beyond the surface the ray meets is not what it shows.
        beyond = float(np.linalg.norm(where - eye)) + BEYOND
        for i in np.argsort(angles).tolist():
            if angles[i] > cone or len(found) >= 6:
                break
            name = names[i]
            if name not in found and float(np.linalg.norm(points[i] - eye)) <= beyond and \
                    in_sight(self.sim, eye, name, points[i], name in self.scene.furniture):
                found[name] = float(angles[i])
        sigma = self.p.point_sigma
        weights = {n: math.exp(-0.5 * (a / sigma) ** 2) * (self.p.point_room_prior if n in self.rooms else 1.0)
                   for n, a in found.items()}
        # Among equals, what the ray meets, then the smaller thing (the cup, then the table under it).
        rank = {n: 0 if n == hit_name else 3 if n in self.rooms else 2 if n in self.scene.furniture else 1
                for n in weights}
        ranked = sorted(weights.items(), key=lambda nw: (-nw[1], rank[nw[0]], nw[0]))
        return tuple((n, round(w, 3)) for n, w in ranked if w >= 0.02)

    def _furniture_near(self, eye: np.ndarray, ray: np.ndarray) -> list[int]:
        """The furniture items whose bounding sphere comes within the cone of the ray."""
        dist = np.linalg.norm(self.furniture_centres - eye, axis=1)
        size = np.arcsin(np.clip(self.furniture_radii / np.maximum(dist, 1e-6), 0.0, 1.0))
        return np.flatnonzero(angles_from(eye, self.furniture_centres, ray) - size
                              < self.p.point_cone).tolist()

    def _nearest_part(self, i: int, eye: np.ndarray, ray: np.ndarray) -> np.ndarray:
        """The point of furniture item ``i`` nearest the ray, as seen from the eye (two
        rounds of: the ray's point abreast of the box, clamped into the box)."""
        lo, hi = self.part_lo[i], self.part_hi[i]
        q = (lo + hi) / 2
        for _ in range(2):
            p = eye + np.maximum((q - eye) @ ray, 0.0)[:, None] * ray
            q = np.clip(p, lo, hi)
        return q[int(np.argmax(unit(q - eye) @ ray))]

    def _name(self, hit: Hit, direction: np.ndarray) -> str:
        """The thing a ray hit: an object, a furniture item (any part of it), the robot, or
        the room whose floor or wall it met."""
        thing = hit.thing
        if (thing in self.scene.objects or thing in self.scene.furniture or thing in self.scene.people
                or thing == "robot"):
            return thing
        back = np.array(hit.point) - 0.15 * direction / np.linalg.norm(direction)
        return self.scene.room_at(back[0], back[1])

    # ------------------------------------------------------------------ released things

    def _settle(self, s: SimState, out: list[Event]) -> None:
        still = []
        for name, since in self.settling:
            if self.sim.robot_holds == name:  # handed over: the robot took it from the hand
                out.append(self._cd(s.t, CD.of("ATRANS", actor=self.user, object=name, from_=self.user, to="robot")))
            elif self.sim.object_resting(name) or s.t - since >= self.p.settle_timeout:
                where = self.scene.support_at(self.sim.object_pose(name).p)
                out.append(self._cd(s.t, CD.of("PTRANS", actor=self.user, object=name, from_=self.hands_atom,
                                               to=where)))
            else:
                still.append((name, since))
        self.settling = still
