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

from .cd import CD
from .events import Event
from .face import Face
from .interface import Interface
from .language import load_language
from .replay import ReplayResult, replay, shared_sim
from .robot import Robot, SimBody, planner_for
from .scripts import context_for
from .sim import Sim
from .trajectory import open_trajectory

AFTER_S = 240.0
"""How long the robot may go on working after the user's trajectory ends, seconds."""
RATE_HZ = 60.0
"""Simulation rate when no trajectory sets one."""


@dataclass(frozen=True)
class Session:
    replay: ReplayResult | None
    events: tuple[Event, ...]
    interface: Interface
    robot: Robot
    end: float
    """Simulation time when the session ended (the robot's last act included)."""


class _Loop:
    """Wires the interface's goals to the robot and keeps the stream in order."""

    def __init__(self, sim: Sim, user: str, on_event: Callable[[Event], None] | None) -> None:
        language = load_language()
        self.sim = sim
        self.user = user
        self.body = SimBody(sim)
        self.robot = Robot(planner_for(sim.scene, language.vocabulary), self.body)
        self.interface = Interface.create(language, self.body.world())
        self.events: list[Event] = []
        self.on_event = on_event
        self.last_t = 0.0
        self.face = Face()

    def emit(self, events: Sequence[Event]) -> None:
        for e in events:
            self.events.append(e)
            if self.on_event:
                self.on_event(e)
            if self.face.see(e):
                self.sim.set_face(self.face.expression)
            if e.cd is not None and e.data.get("goal") and e.source in ("fusion", "script"):
                self.robot.submit(e.cd, e.t)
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
        self.relax_face(t)
        self.emit(self.interface.tick(t))
        self.emit(self.robot.advance(t, max(0.0, t - self.last_t)))
        self.last_t = t

    def finish(self) -> float:
        """Let the robot finish its work, the user standing still."""
        t = self.last_t
        self.emit(self.interface.finish(t))
        dt = 1.0 / RATE_HZ
        deadline = t + AFTER_S
        while self.robot.busy and t < deadline:
            self.sim.idle(dt)
            t += dt
            self.relax_face(t)
            self.emit(self.robot.advance(t, dt))
        self.emit([Event(t, "world", cd) for cd in self.body.world().facts()])
        return t


def _moves(cd: CD, who: str) -> bool:
    return cd.primitive == "PTRANS" and cd.get("ACTOR") == who and cd.get("OBJECT") == who


def run_session(trajectory: str | Path, on_event: Callable[[Event], None] | None = None,
                on_frame: Callable[[float], None] | None = None, **replay_options: object) -> Session:
    """Replay ``trajectory``: understand it, plan, and let the robot act, as it goes."""
    with open_trajectory(trajectory) as reader:
        user, scene = reader.header.user, reader.header.scene
    sim = replay_options.pop("sim", None) or shared_sim(scene, visual=replay_options.get("snapshots") is not None)
    holder: list[_Loop] = []

    def loop() -> _Loop:
        if not holder:  # once the replay has reset the simulation
            holder.append(_Loop(sim, user, on_event))  # type: ignore[arg-type]
        return holder[0]

    def frame(t: float) -> None:
        loop().frame(t)
        if on_frame:
            on_frame(t)

    result = replay(trajectory, on_event=lambda e: loop().heard(e), on_frame=frame, sim=sim,  # type: ignore[arg-type]
                    **replay_options)  # type: ignore[arg-type]
    end = loop().finish()
    lp = loop()
    return Session(result, tuple(lp.events), lp.interface, lp.robot, end)


def say_session(hypotheses: Sequence[str], speaker: str = "user", context: str | None = None,
                on_event: Callable[[Event], None] | None = None, scene: str = "kitchen") -> Session:
    """One utterance (an N-best list) from the scene's initial state, carried out."""
    sim = shared_sim(scene)
    sim.reset(RATE_HZ, speaker if speaker in sim.scene.people else "")
    lp = _Loop(sim, speaker, on_event)
    script = context_for(context, lp.interface.language) if context and context != "none" else None
    lp.emit(lp.interface.speech(0.0, speaker, list(hypotheses), script=script.script if script else None))
    lp.emit(lp.interface.finish(0.0))
    end = lp.finish()
    return Session(None, tuple(lp.events), lp.interface, lp.robot, end)
