"""Replaying a trajectory in the SAPIEN house: drive the avatar, perceive, take pictures.

The event stream comes out as it happens (``on_event``), so a bad record halfway through a
file still leaves everything perceived before it written.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from ..core.errors import VirbotError
from ..core.events import Event
from ..core.files import display, project_root
from ..core.geometry import Pose
from ..core.images import save_png
from ..house.perception import Perceiver, speech_event
from ..house.posture import initial_pose
from ..house.sim import Sim
from ..house.trajectory import HANDS, Header, Record, SpeechRecord, Trajectory, open_trajectory

log = logging.getLogger("virbot")
"""Timings, for `-v`: where a picture's time goes (the first one pays for the shaders)."""

if TYPE_CHECKING:
    from .house import House


@dataclass(frozen=True)
class ReplayResult:
    events: tuple[Event, ...]
    frames: int
    duration: float
    """Seconds of trajectory time replayed."""
    snapshots: tuple[Path, ...]


def replay(house: House, trajectory: str | Path | Trajectory, *, on_event: Callable[[Event], None] | None = None,
           sim: Sim | None = None, snapshots: Path | None = None, every: float = 1.0,
           camera: str = "kitchen", size: tuple[int, int] = (640, 480), until: float | None = None,
           on_frame: Callable[[float], None] | None = None, keep_events: bool = True) -> ReplayResult:
    """Replay a trajectory (a file, a bundled name, or one in memory) and perceive; stop
    after ``until`` seconds. Without ``keep_events`` the result holds no events (they went
    to ``on_event``): a long trajectory then costs no memory per event.

    It runs in ``house``'s simulation (or ``sim``, that simulation seen through a wrapper).
    With ``snapshots`` a picture from ``camera`` is saved every ``every`` seconds: that needs
    a house built with ``visual=True``.
    """
    if isinstance(trajectory, Trajectory):
        base = Path(trajectory.source).parent if trajectory.source else Path.cwd()
        if not base.is_absolute() and not base.is_dir():
            base = project_root() / base  # sources are written relative to the project
        where = trajectory.source or "<trajectory>"
        return _run(house, trajectory.header, where, decoded(house, iter(trajectory.records), base, where),
                    sim, on_event, snapshots, every, camera, size, until, on_frame, keep_events)
    with open_trajectory(trajectory) as reader:
        return _run(house, reader.header, reader.where, decoded(house, iter(reader), reader.path.parent, reader.where),
                    sim, on_event, snapshots, every, camera, size, until, on_frame, keep_events)


def decoded(house: House, records: Iterator[Record], base: Path, where: str) -> Iterator[Record]:
    """Speech records that carry only audio (``"audio": "file.wav"``, relative to the
    trajectory's folder) get the house recogniser's N-best list before anything reads them."""
    for line, rec in enumerate(records, 2):  # the header is line 1; blank lines come only at the end
        if isinstance(rec, SpeechRecord) and rec.audio and not rec.nbest:
            from ..speech.recogniser import with_decoded_audio

            try:
                decoded = with_decoded_audio(rec, base, house.recogniser())
            except VirbotError as e:
                raise VirbotError(f"audio {e}", where, line) from None
            if isinstance(decoded, SpeechRecord):  # a speech record comes back as one
                rec = decoded
        yield rec


def _run(house: House, h: Header, where: str, records: Iterator[Record], sim: Sim | None,
         on_event: Callable[[Event], None] | None, snapshots: Path | None, every: float, camera: str,
         size: tuple[int, int], until: float | None, on_frame: Callable[[float], None] | None,
         keep_events: bool) -> ReplayResult:
    events: list[Event] = []

    def emit(e: Event) -> None:
        if keep_events:
            events.append(e)
        if on_event:
            on_event(e)

    player = Player(house, h, where, sim, emit, on_frame, snapshots, every, camera, size)
    for rec in records:
        if until is not None and rec.t > until + 1e-9:
            break
        player.play(rec)
    return ReplayResult(tuple(events), player.frames, player.t, tuple(player.shots))


class Player:
    """A user's records played into the simulation one at a time: the avatar driven, what it
    did perceived and heard, events out as they happen. A recorded trajectory is played
    through it in one go; a live session (:mod:`~virbot_vr.app.dialogue`) feeds it the records
    the user simulator acts out turn by turn."""

    def __init__(self, house: House, header: Header, where: str, sim: Sim | None, emit: Callable[[Event], None],
                 on_frame: Callable[[float], None] | None = None, snapshots: Path | None = None,
                 every: float = 1.0, camera: str = "kitchen", size: tuple[int, int] = (640, 480)) -> None:
        """Resets the simulation for ``header``'s user and rate (``where`` names the source in errors)."""
        self.sim = sim if sim is not None else house.sim
        if snapshots is not None and not self.sim.visual:
            raise VirbotError(f"cannot take snapshots: {self.sim.why_not_visual}")
        if self.sim.scene.name != header.scene:
            raise VirbotError(f"the trajectory is for scene {header.scene!r}, the simulation holds "
                              f"{self.sim.scene.name!r}", where, 1)
        if header.user not in self.sim.scene.people:
            raise VirbotError(f"the scene has no avatar settings for {header.user!r}", where, 1)
        self.sim.reset(header.rate_hz, header.user)
        self.perceiver = Perceiver(self.sim.scene, house.language.vocabulary, self.sim, header.user, header.rate_hz)
        self.emit = emit
        self.on_frame = on_frame
        self.snapshots, self.every, self.camera, self.size = snapshots, every, camera, size
        self.shots: list[Path] = []
        self.frames = 0
        self.t = 0.0
        self._next_shot = 0.0

    def play(self, rec: Record) -> None:
        """One record: words heard, or a frame of the avatar simulated and perceived."""
        self.t = rec.t
        if isinstance(rec, SpeechRecord):
            self.emit(speech_event(rec))
            return
        state = self.sim.step(rec.t, rec.head, rec.hands, rec.grips)
        self.frames += 1
        for e in self.perceiver.step(state):
            self.emit(e)
        if self.snapshots is not None and rec.t + 1e-9 >= self._next_shot:
            path = self.snapshots / f"{self.camera}-{rec.t:07.2f}.png"
            save_png(self.sim.render(self.camera, *self.size), path)
            self.shots.append(path)
            self._next_shot += self.every
        if self.on_frame:
            self.on_frame(rec.t)


def snapshot(house: House, out: Path, trajectory: str | Path | None = None, at: float | None = None,
             camera: str = "kitchen", size: tuple[int, int] = (640, 480)) -> Path:
    """A picture of the house (built ``visual=True``) from a named camera: at the start, or
    ``at`` seconds into a trajectory (replayed up to then)."""
    (shot,) = snapshots(house, [Shot(camera, at, out)], trajectory, size)
    return shot


@dataclass(frozen=True)
class Shot:
    """One picture asked for: from ``camera``, ``at`` seconds into the trajectory (None: at
    its start, or the scene's), into ``out``."""

    camera: str
    at: float | None
    out: Path


def snapshots(house: House, shots: Sequence[Shot], trajectory: str | Path | None = None,
              size: tuple[int, int] = (640, 480)) -> list[Path]:
    """Pictures of the house (built ``visual=True``) from one build and, for a trajectory, one
    replay: each time's pictures are taken when the replay reaches it (after its last frame
    at or before that time), a shot with no time after the whole trajectory (without one, of
    the scene as it starts); the paths, in the order asked."""
    sim = house.sim
    for shot in shots:  # an unknown camera is refused before anything is replayed
        if shot.camera not in sim.scene.cameras:
            raise VirbotError(f"unknown camera {shot.camera!r} (cameras: {', '.join(sim.scene.cameras)})")

    def take(at: float | None) -> None:
        for shot in shots:
            if shot.at == at:
                started = time.perf_counter()
                picture = sim.render(shot.camera, *size)
                rendered = time.perf_counter()
                save_png(picture, shot.out)
                log.debug(f"# {shot.out}: rendered in {1000 * (rendered - started):.0f} ms, "
                          f"PNG in {1000 * (time.perf_counter() - rendered):.0f} ms")

    if trajectory is None:
        if any(shot.at is not None for shot in shots):
            raise VirbotError("a time into a trajectory (--at) needs the trajectory")
        _stand_at_the_start(sim)
        take(None)
        return [shot.out for shot in shots]
    times = sorted({shot.at for shot in shots if shot.at is not None})
    whole = any(shot.at is None for shot in shots)  # "at its end": after the whole trajectory
    with open_trajectory(trajectory) as reader:
        player = Player(house, reader.header, reader.where, None, lambda e: None)
        for rec in decoded(house, iter(reader), reader.path.parent, reader.where):
            while times and rec.t > times[0] + 1e-9:
                take(times.pop(0))
            if not (times or whole):
                break
            player.play(rec)
    late = [t for t in times if t > player.t + 1e-6]
    if late:
        raise VirbotError(f"--at {late[0]:g} s is after the trajectory's end ({player.t:.2f} s)",
                          display(Path(trajectory)))
    for t in times:
        take(t)
    if whole:
        take(None)
    return [shot.out for shot in shots]


def _stand_at_the_start(sim: Sim) -> None:
    """The scene as it starts: the person who starts in it (an arena: nobody) where they stand."""
    sim.reset()
    user = next((n for n in sim.scene.start if n in sim.scene.people), next(iter(sim.scene.people), ""))
    if user:
        start = initial_pose(sim.scene, user)
        sim.step(start.t, start.head, start.hands, start.grips)
    else:  # nobody in the house (an arena before its episode): the avatar waits out of sight
        away = Pose.of((0.0, 0.0, -10.0))
        sim.step(0.0, away, {h: away for h in HANDS}, {h: 0.0 for h in HANDS})
