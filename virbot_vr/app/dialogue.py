"""A multi-turn session typed or read line by line (``virbot session``): what the user says,
shows and does, one turn a line, in one house whose state runs on between the turns.

The user is acted out by the user simulator (:mod:`~virbot_vr.house.usersim`), so a typed
``point cup`` is an arm raised in the SAPIEN house and read by perception like a recorded
one, with no shortcut to what was meant; words go in as a speech record. A turn's records
are played at once (:class:`~virbot_vr.app.replay.Player`), the robot acting frame by frame
meanwhile, and the turn lasts until the fusion window of what was said has closed: the robot
may still be at work when the next turn begins (``stop`` can call it off; ``wait`` lets it
finish). Input ended, the session waits for the robot's last goal, as a replay does.

A line is one of:

- ``point TARGET [left|right]``: point at a thing, furniture, place or person;
- ``point-at X Y Z``: point at a point of the house (metres);
- ``hold OBJECT [left|right]`` (or ``grab``), ``put FURNITURE``: take a thing, set it down;
- ``walk PLACE``, ``look TARGET``, ``open DOOR``, ``close DOOR``, ``sit``, ``stand``;
- ``wait [SECONDS]``: time passes (without seconds: until the robot is idle);
- ``say WORDS``, or any other line: words said to the robot (a command, an answer, a question);
- a blank line or ``# a comment``: nothing.

An action word followed by what is not its arguments is words ("look for the cup" is said).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from types import MappingProxyType
from typing import Any

from ..core.errors import VirbotError
from ..core.events import Event
from ..core.geometry import yaw_of
from ..house.perception import speech_event
from ..house.pointer import PointingHabit
from ..house.scene import Scene
from ..house.sim import Sim
from ..house.trajectory import MAX_UTTERANCE, Header, PoseRecord, SpeechRecord, open_trajectory
from ..house.usersim import UserSim, act, speaking_s, story_step
from .house import House
from .replay import Player, decoded
from .session import AFTER_S, RATE_HZ, Session, SessionResult

_ACTION_WORDS = {"grab": "grab", "hold": "grab"}
"""Line words that name a story action by another name."""
_ONE_NAME = {"walk": "to", "look": "at", "point": "at", "grab": "object", "put": "on", "open": "door",
             "close": "door"}
"""Actions that take one name, and the story argument it fills."""
_SETTLE_S = 0.5
"""How long the user stands still after the last line, so the last gesture is seen out."""


@dataclass(frozen=True)
class Turn:
    """One line of a session: ``do`` is ``say``, ``wait`` or a user simulator action."""

    line: int
    do: str
    args: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))
    text: str = ""


def parse_turn(text: str, line: int, scene: Scene, where: str) -> Turn | None:
    """The turn a line says (None for a blank line or a comment); a bad action is a
    VirbotError naming ``where`` and the line."""
    text = text.strip()
    if not text or text.startswith("#"):
        return None
    word, _, rest = text.partition(" ")
    word, rest = word.lower(), rest.strip()
    if len(text) > MAX_UTTERANCE:
        raise VirbotError(f"a line of {len(text)} characters: at most {MAX_UTTERANCE}", where, line)
    if word == "say":
        if not rest:
            raise VirbotError("say: nothing to say", where, line)
        return Turn(line, "say", text=rest)
    parts = rest.split()
    if word == "wait" and len(parts) <= 1:
        if not parts:
            return Turn(line, "wait")
        try:
            seconds = float(parts[0])
        except ValueError:
            return Turn(line, "say", text=text)  # "wait here": words
        if not 0 < seconds <= AFTER_S:
            raise VirbotError(f"wait: seconds must be a number above 0 and up to {AFTER_S:g}", where, line)
        return Turn(line, "wait", MappingProxyType({"for": seconds}))
    if word == "point-at":
        try:
            xyz = [float(p) for p in parts]
        except ValueError:
            xyz = []
        if len(xyz) != 3 or not all(math.isfinite(v) for v in xyz):
            raise VirbotError("point-at: give a point as three numbers, X Y Z in metres", where, line)
        return _checked(line, {"do": "point", "at": xyz}, scene, where)
    do = _ACTION_WORDS.get(word, word)
    if do in ("sit", "stand") and not parts:
        return _checked(line, {"do": do}, scene, where)
    if do in _ONE_NAME and 1 <= len(parts) <= 2 and (len(parts) == 1 or parts[1] in ("left", "right")):
        spec: dict[str, Any] = {"do": do, _ONE_NAME[do]: parts[0]}
        if len(parts) == 2:
            spec["hand"] = parts[1]
        try:
            return _checked(line, spec, scene, where)
        except VirbotError:
            if not _names(scene, parts[0]):
                return Turn(line, "say", text=text)  # "walk faster": words, not a place
            raise
    return Turn(line, "say", text=text)


def _checked(line: int, spec: dict[str, Any], scene: Scene, where: str) -> Turn:
    step = story_step(spec, line, scene, where)
    return Turn(line, step.do, step.args)


def _names(scene: Scene, word: str) -> bool:
    return any(word in names for names in (scene.objects, scene.furniture, scene.places, scene.people))


class Dialogue:
    """A session of turns in ``house``: the user simulator acts each out, the house perceives
    it, the interface and the robot answer. ``habit`` is how the user points (an ideal
    pointer by default); ``seed`` draws its noise. ``after``: a recorded user's trajectory
    played first (the robot acting on it, as in a replay); the turns go on from where that
    user stood, acted by them, and ``user`` may be someone else in the house, who then
    only speaks (the avatar is the recorded user's). ``sim``: the house's simulation seen
    through a wrapper that watches it (the plots' sampler), if any."""

    def __init__(self, house: House, user: str, on_event: Callable[[Event], None] | None = None,
                 habit: PointingHabit | None = None, seed: int = 0, after: str | Path | None = None,
                 sim: Sim | None = None) -> None:
        scene = house.scene
        self.speaker = user
        self._played = 0
        if after is None:
            if user not in scene.people or user not in scene.start:
                people = ", ".join(p for p in scene.people if p in scene.start) or "nobody"
                raise VirbotError(f"{user!r} has no avatar in the {scene.name} scene to act the turns "
                                  f"(people: {people})")
            header = Header(scene.name, user, RATE_HZ, MappingProxyType({}))
            self.player = Player(house, header, "<session>", sim, self._heard, self._frame)
            self.session = Session(house, user, on_event, sim=sim)
            self.user = UserSim(scene, user, scene.start[user].at, RATE_HZ, seed, habit=habit)
            return
        with open_trajectory(after) as reader:
            header = reader.header
            if user != header.user and house.language.vocabulary.kind(user) != "person":
                raise VirbotError(f"{user!r} is nobody of the {scene.name} scene")
            self.player = Player(house, header, reader.where, sim, self._heard, self._frame)
            self.session = Session(house, header.user, on_event, sim=sim)
            last: PoseRecord | None = None
            for rec in decoded(house, iter(reader), reader.path.parent, reader.where):
                self.player.play(rec)
                last = rec if isinstance(rec, PoseRecord) else last
        t = self.session.settle()  # the robot finishes what the recorded user asked
        self.user = _standing_where(scene, header.user, last, header.rate_hz, seed, habit)
        self.user.frame = int(round(t * header.rate_hz)) + 1

    def _heard(self, e: Event) -> None:
        self.session.heard(e)

    def _frame(self, t: float) -> None:
        self.session.frame(t)

    def turn(self, turn: Turn, where: str = "<session>") -> None:
        """Act one turn out, then stand by until what was said has been fused."""
        u = self.user
        self._see_the_house()
        try:
            if turn.do == "say" and self.speaker == u.user:
                u.say([(turn.text, 1.0)])
            elif turn.do == "say":  # someone beside the recorded user speaks: heard, not acted
                self._play()
                heard = speech_event(SpeechRecord(u.t, ((turn.text, 1.0),), end=u.t + speaking_s(turn.text)))
                self._heard(replace(heard, data={**heard.data, "speaker": self.speaker}))
                u.wait(speaking_s(turn.text))
            elif turn.do == "wait" and "for" in turn.args:
                u.wait(float(turn.args["for"]))
            elif turn.do == "wait":
                self._play()
                waited = 0.0
                while self.session.robot.busy and waited < AFTER_S:
                    u.wait(_SETTLE_S)
                    waited += _SETTLE_S
                    self._play()
            else:
                act(u, turn.do, turn.args)
        except VirbotError as e:
            said = e.message if e.message.startswith(f"{turn.do}:") else f"{turn.do}: {e.message}"
            raise VirbotError(said, where, turn.line) from None
        self._play()
        while (due := self.session.interface.waiting()) is not None and self.session.last_t < due:
            u.wait(1.0 / RATE_HZ)
            self._play()

    def finish(self) -> SessionResult:
        """Input has ended: the user stands still a moment, the robot finishes; the result."""
        self.user.wait(_SETTLE_S)
        self._play()
        self.session.finish()
        return self.session.result()

    def _play(self) -> None:
        records = self.user.records
        for rec in records[self._played:]:
            self.player.play(rec)
        self._played = len(records)

    def _see_the_house(self) -> None:
        """The user sees where things are now (the robot may have moved them): what they
        point at and reach for is where it lies, not where the scene first put it."""
        sim, u = self.player.sim, self.user
        for hand, (name, _) in list(u.held.items()):
            if sim.grips[hand].obj != name:  # the robot took it: the hand opens
                del u.held[hand]
                u.grips[hand] = 0.0
        held = {name for name, _ in u.held.values()}
        for name in sim.scene.objects:
            if name not in held:
                u.objects[name] = sim.object_pose(name)
        u.doors.update(sim.door_angles())


def _standing_where(scene: Scene, user: str, last: PoseRecord | None, rate_hz: float, seed: int,
                    habit: PointingHabit | None) -> UserSim:
    """The user simulator taking over from a recorded user's last frame: where they stood,
    facing as they faced, seated if their eyes were low."""
    if last is None:
        return UserSim(scene, user, scene.start[user].at, rate_hz, seed, habit=habit)
    xy = (float(last.head.p[0]), float(last.head.p[1]))
    near = min(scene.places, key=lambda n: math.dist(scene.places[n].xy, xy))
    drop = scene.avatar.seated_drop
    seated = float(last.head.p[2]) < scene.people[user].eye_height - drop / 2
    return UserSim(scene, user, near, rate_hz, seed, seated=seated, yaw=yaw_of(last.head.q), xy=xy, habit=habit)


def run_dialogue(house: House, lines: Iterable[str], user: str, where: str = "<session>",
                 on_event: Callable[[Event], None] | None = None, habit: PointingHabit | None = None,
                 seed: int = 0, on_error: Callable[[VirbotError], bool] | None = None,
                 after: str | Path | None = None, sim: Sim | None = None) -> SessionResult:
    """Every turn of ``lines`` (after the recorded user ``after``, if given), then the end; a
    bad line goes to ``on_error`` (True: go on, as a prompt does) or, without it, is raised."""
    dialogue = Dialogue(house, user, on_event, habit, seed, after, sim)
    for n, text in enumerate(lines, 1):
        try:
            turn = parse_turn(text, n, house.scene, where)
            if turn is not None:
                dialogue.turn(turn, where)
        except VirbotError as e:
            if on_error is None or not on_error(e):
                raise
    return dialogue.finish()
