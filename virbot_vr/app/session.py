"""A whole session: the human/robot interface listening, the planner deciding, the robot
acting, all in one simulation and on one event stream, in time order.

`run_session` replays a recorded user: perception and speech events go into the interface;
the goals it issues (fused commands, robot steps of scripts) go to the robot, which carries
them out frame by frame while the user goes on. `say_session` does the same for one
utterance from the scene's initial state.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from ..core.cd import CD
from ..core.events import Event
from ..body.face import Face
from ..mind.interface import Interface
from ..language.understanding import load_language
from .replay import ReplayResult, replay, shared_sim
from ..body.robot import Robot, SimBody, planner_for
from ..mind.scripts import context_for
from ..house.sim import Sim
from ..house.trajectory import open_trajectory

AFTER_S = 240.0
"""How long the robot may work on one goal after the user's trajectory has ended, seconds.
The session waits for every goal left (at most the one under way and QUEUE_LIMIT waiting);
one still unfinished after AFTER_S of work is dropped with an event, and the CLI exits 1."""
RATE_HZ = 60.0
"""Simulation rate when no trajectory sets one."""


@dataclass(frozen=True)
class Session:
    replay: ReplayResult | None
    events: tuple[Event, ...]
    """Every event, in time order (empty when the session was told not to keep them)."""
    interface: Interface
    robot: Robot
    end: float
    """Simulation time when the session ended (the robot's last act included)."""
    dropped: tuple[CD, ...] = ()
    """Goals given up unfinished when the session ended (each has its event)."""


class LiveSession:
    """A session as it runs: the interface's goals wired to the robot, one clock, one stream.

    Events go to ``on_event`` as they happen; ``keep_events`` keeps them for the result too
    (a long session that streams them to a file needs not hold them all in memory).
    """

    def __init__(self, sim: Sim, user: str, on_event: Callable[[Event], None] | None = None,
                 keep_events: bool = True) -> None:
        language = load_language()
        self.sim = sim
        self.user = user
        self.body = SimBody(sim)
        self.robot = Robot(planner_for(sim.scene, language.vocabulary), self.body)
        self.interface = Interface.create(language, self.body.world())
        self.events: list[Event] = []
        self.keep_events = keep_events
        self.on_event = on_event
        self.last_t = 0.0
        """The time of the last frame the robot acted in."""
        self.heard_t = 0.0
        """The time of the latest event heard (a speech record may come after the last frame)."""
        self.face = Face()

    def emit(self, events: Sequence[Event]) -> None:
        for e in events:
            if self.keep_events:
                self.events.append(e)
            if self.on_event:
                self.on_event(e)
            if self.face.see(e):
                self.sim.set_face(self.face.expression)
            if e.cd is not None and e.data.get("goal") and e.source in ("fusion", "script"):
                speaker = e.data.get("speaker") or e.data.get("actor") or self.user
                self.emit(self.robot.submit(e.cd, e.t, speaker))
            if e.source == "perception" and e.cd is not None:
                if _moves(e.cd, self.user):
                    self.body.people[self.user] = str(e.cd.get("TO"))
                thing = e.cd.get("OBJECT")
                if isinstance(thing, str) and thing in self.sim.scene.objects:
                    self.body.notice(thing)
            if e.source in ("robot", "perception"):
                # One world model: what the robot knows, and what the VR system saw the user do.
                self.interface.world = self.body.world()

    def heard(self, e: Event) -> None:
        """One perception or speech event: into the stream, then to the interface."""
        self.heard_t = max(self.heard_t, e.t)
        self.emit([e])
        # audio the recogniser heard nothing in comes as an empty list: the robot asks again
        if e.source == "speech" and (e.data.get("nbest") or e.data.get("audio")):
            self.emit(self.interface.speech(e.t, e.data.get("speaker", self.user), [h for h, _ in e.data["nbest"]]))
        elif e.source == "perception" and e.cd is not None:
            self.emit(self.interface.percept(e.t, e.cd))

    def relax_face(self, t: float) -> None:
        if self.face.at(t):
            self.sim.set_face(self.face.expression)

    def frame(self, t: float) -> None:
        """The simulation has reached ``t`` (a user frame): fuse what is due, let the robot act."""
        self._step(t, max(0.0, t - self.last_t))

    def idle(self, dt: float = 1.0 / RATE_HZ) -> float:
        """Let ``dt`` seconds pass with the user standing still; the new time."""
        self.sim.idle(dt)
        self._step(self.last_t + dt, dt)
        return self.last_t

    def _step(self, t: float, dt: float) -> None:
        self.relax_face(t)
        self.emit(self.interface.tick(t))
        self.emit(self.robot.advance(t, dt))
        self.last_t = t

    def finish(self, after_s: float = AFTER_S) -> float:
        """The user has stopped: time goes on until the last words' fusion window has closed
        and the robot has done every goal left, each given ``after_s`` seconds of work (a goal
        still unfinished then is dropped, with its event); the end time."""
        dt = 1.0 / RATE_HZ
        # Words heard after the last frame (a trajectory that ends with a speech record): the
        # clock goes on from them, so nothing that follows is dated before them.
        self.last_t = max(self.last_t, self.heard_t)
        due = self.interface.waiting()
        while due is not None and self.last_t < due:
            self.idle(dt)
            due = self.interface.waiting()
        t = self.last_t
        self.emit(self.interface.finish(t))
        after = t
        while self.robot.busy:
            if self.robot.current is not None and t - max(self.robot.started, after) > after_s:
                self.emit(self.robot.drop(t, f"the session ended: not done after {after_s:g} s of work"))
                continue
            t = self.idle(dt)
        self.emit([Event(t, "world", cd) for cd in self.body.world().facts()])
        return t

    def result(self, replay: ReplayResult | None = None) -> Session:
        """The session so far, as a value."""
        return Session(replay, tuple(self.events), self.interface, self.robot, self.last_t,
                       tuple(self.robot.dropped))


def live_session(user: str = "user", scene: str = "kitchen", on_event: Callable[[Event], None] | None = None,
                 keep_events: bool = True) -> LiveSession:
    """A session from the scene's initial state, with ``user`` speaking (and, when the scene
    has an avatar for them, standing where they start)."""
    sim = shared_sim(scene)
    sim.reset(RATE_HZ, user if user in sim.scene.people else "")
    return LiveSession(sim, user, on_event, keep_events)


def _moves(cd: CD, who: str) -> bool:
    return cd.primitive == "PTRANS" and cd.get("ACTOR") == who and cd.get("OBJECT") == who


def run_session(trajectory: str | Path, on_event: Callable[[Event], None] | None = None,
                on_frame: Callable[[float], None] | None = None, keep_events: bool = True,
                **replay_options: object) -> Session:
    """Replay ``trajectory``: understand it, plan, and let the robot act, as it goes."""
    with open_trajectory(trajectory) as reader:
        user, scene = reader.header.user, reader.header.scene
    sim = replay_options.pop("sim", None) or shared_sim(scene, visual=replay_options.get("snapshots") is not None)
    holder: list[LiveSession] = []

    def live() -> LiveSession:
        if not holder:  # once the replay has reset the simulation
            holder.append(LiveSession(sim, user, on_event, keep_events))  # type: ignore[arg-type]
        return holder[0]

    def frame(t: float) -> None:
        live().frame(t)
        if on_frame:
            on_frame(t)

    result = replay(trajectory, on_event=lambda e: live().heard(e), on_frame=frame, sim=sim,  # type: ignore[arg-type]
                    keep_events=keep_events, **replay_options)  # type: ignore[arg-type]
    live().finish()
    return live().result(result)


def say_session(hypotheses: Sequence[str], speaker: str = "user", context: str | None = None,
                on_event: Callable[[Event], None] | None = None, scene: str = "kitchen") -> Session:
    """One utterance (an N-best list) from the scene's initial state, carried out."""
    lp = live_session(speaker, scene, on_event)
    script = context_for(context, lp.interface.language) if context and context != "none" else None
    lp.emit(lp.interface.speech(0.0, speaker, list(hypotheses), script=script.script if script else None))
    lp.finish()
    return lp.result()
