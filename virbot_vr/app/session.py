"""A whole session: the human/robot interface listening, the planner deciding, the robot
acting, all in one simulation and on one event stream, in time order.

A :class:`Session` runs in a :class:`~virbot_vr.app.house.House` and takes its parts from
it (simulation, floor map, rule engines, scripts, language): nothing is built per command.
`run_session` replays a recorded user: perception and speech events go into the interface;
the goals it issues (fused commands, robot steps of scripts) go to the robot, which carries
them out frame by frame while the user goes on. `say_session` does the same for one
utterance from the scene's initial state.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from ..body.face import Face
from ..body.robot import Robot, SimBody
from ..core.cd import CD, Quote
from ..core.events import Event, Source
from ..core.world import WorldState
from ..house.perception import speech_event
from ..house.sim import Sim
from ..house.trajectory import SpeechRecord, Trajectory, open_trajectory
from ..mind.interface import Interface
from .replay import ReplayResult, replay

if TYPE_CHECKING:
    from .house import House

AFTER_S = 240.0
"""How long the robot may work on one goal after the user's trajectory has ended, seconds.
The session waits for every goal left (at most the one under way and QUEUE_LIMIT waiting);
one still unfinished after AFTER_S of work is dropped with an event, and the CLI exits 1."""
RATE_HZ = 60.0
"""Simulation rate when no trajectory sets one."""


@dataclass(frozen=True)
class SessionResult:
    """What a session left: its events, the interface and robot as they ended, the goals
    dropped. ``interface`` and ``robot`` are the live objects, for questions asked after."""

    replay: ReplayResult | None
    """The perception side of a replayed trajectory (None for a session of words alone)."""
    events: tuple[Event, ...]
    """Every event, in time order (empty when the session was told not to keep them)."""
    interface: Interface
    robot: Robot
    end: float
    """Simulation time when the session ended (the robot's last act included)."""
    dropped: tuple[CD, ...] = ()
    """Goals given up unfinished when the session ended (each has its event)."""

    @property
    def world(self) -> WorldState:
        """The world model as the session ended: what the robot knows and the VR system saw."""
        return self.interface.world

    @property
    def answers(self) -> tuple[Event, ...]:
        """The questions answered (``answer`` events), in order."""
        return tuple(e for e in self.events if e.source == Source.ANSWER)

    @property
    def ok(self) -> bool:
        """Every goal carried out and none dropped; with no goal, a question answered (words
        not understood, or a command only asked back about, are not ok)."""
        if self.dropped:
            return False
        results = self.robot.results
        if not results:
            return any(e.source == Source.ANSWER for e in self.events)
        return all(r.ok for r in results)

    def lines(self) -> list[str]:
        """The events as the CLI prints them."""
        return [e.line() for e in self.events]


@dataclass(frozen=True)
class Reply:
    """One question put to the interface, and what it said back."""

    question: str
    events: tuple[Event, ...]
    """Everything the interface emitted for it (the reading chosen, the answer)."""

    @property
    def answered(self) -> bool:
        return any(e.source == Source.ANSWER for e in self.events)

    @property
    def text(self) -> str:
        """The first answer's words ("" when the question was not understood)."""
        return next((e.text for e in self.events if e.source == Source.ANSWER), "")

    def lines(self) -> list[str]:
        """The question and what the robot said, as ``virbot ask`` prints them: ``> question``,
        then each answer's words, its CD and its basis in brackets; words that are no question
        the robot can answer get its reply to them (a request to repeat, naming the word it
        did not know), marked ``[not answered]``."""
        out = [f"> {self.question}"]
        for e in self.events:
            if e.source == Source.ANSWER:
                out.append(f"{e.text}" + (f"  {e.cd}" if e.cd else "") + f"  [{e.data['basis']}]")
            elif e.source == Source.LANGUAGE and e.cd is not None and e.cd.primitive == "SPEAK":
                words = e.cd.get("OBJECT")
                out.append(f"{words.text if isinstance(words, Quote) else words}  {e.cd}  [not answered]")
        return out


class Session:
    """A session as it runs: the interface's goals wired to the robot, one clock, one stream.

    Built on the house's simulation as it stands (:meth:`House.session` resets it first);
    one session at a time per house, since they share its simulation and planner. Events go
    to ``on_event`` as they happen; ``keep_events`` keeps them for the result too (a long
    session that streams them to a file needs not hold them all in memory).
    """

    def __init__(self, house: House, user: str = "user", on_event: Callable[[Event], None] | None = None,
                 keep_events: bool = True, sim: Sim | None = None) -> None:
        """``sim``: the house's simulation seen through a wrapper (the viewer's), if any."""
        self.house = house
        self.sim = sim if sim is not None else house.sim
        self.user = user
        self.body = SimBody(self.sim, floor=house.floor)
        house.planner.reset()
        self.robot = Robot(house.planner, self.body)
        self.interface = Interface.create(house.language, self.body.world(), house.fusion, house.scripts)
        self.interface.memory.watched = frozenset({user})  # the VR system tracks the user
        self.interface.tracker.watched = frozenset({user})
        self.events: list[Event] = []
        self.keep_events = keep_events
        self.on_event = on_event
        self.last_t = 0.0
        """The time of the last frame the robot acted in."""
        self.heard_t = 0.0
        """The time of the latest event heard (a speech record may come after the last frame)."""
        self.face = Face()

    # -- the public steps
    def say(self, text_or_nbest: str | Sequence[str], speaker: str | None = None,
            context: str | None = None) -> tuple[Event, ...]:
        """Words said now (a sentence, or an N-best list best first), read in ``context``'s
        script when named, then carried out: time goes on until the fusion window has closed
        and the robot has done what they asked. The events that followed, in order."""
        start = len(self.events)
        speaker = speaker or self.user
        script = self.house.script(context) if context and context != "none" else None
        nbest = _nbest(text_or_nbest)
        self.emit([heard_words(self.last_t, speaker, nbest)])
        self.emit(self.interface.speech(self.last_t, speaker, nbest, script=script))
        self.settle()
        return tuple(self.events[start:])

    def ask(self, question: str, speaker: str | None = None) -> Reply:
        """A question about the world as the session knows it now, answered at once; the
        events go to the stream (a command among the words waits for the next step)."""
        reply = answer(self.interface, max(self.last_t, self.heard_t), speaker or self.user, question)
        self.emit(reply.events)
        return reply

    @property
    def world(self) -> WorldState:
        """The world model now."""
        return self.interface.world

    # -- the stream
    def emit(self, events: Sequence[Event]) -> None:
        for e in events:
            self.interface.memory.note(e)
            if self.keep_events:
                self.events.append(e)
            if self.on_event:
                self.on_event(e)
            if self.face.see(e):
                self.sim.set_face(self.face.expression)
            if e.cd is not None and e.data.get("goal") and e.source in (Source.FUSION, Source.SCRIPT):
                speaker = e.data.get("speaker") or e.data.get("actor") or self.user
                self.emit(self.robot.submit(e.cd, e.t, speaker))
            if e.source == Source.PERCEPTION and e.cd is not None:
                if _moves(e.cd, self.user):
                    self.body.people[self.user] = str(e.cd.get("TO"))
                # What the user handled, and what their pointing showed: the VR system sees
                # the things along the ray as it reads it, so the robot need not search for them.
                shown = [e.cd.get("TO"), *(n for n, _ in e.data.get("candidates", ()))] \
                    if e.cd.primitive == "ATTEND" else [e.cd.get("OBJECT")]
                for thing in shown:
                    if isinstance(thing, str) and thing in self.sim.scene.objects:
                        self.body.notice(thing)
            if e.source in (Source.ROBOT, Source.PERCEPTION):
                # One world model: what the robot knows, and what the VR system saw the user do.
                self.interface.world = self.body.world()

    def heard(self, e: Event) -> None:
        """One perception or speech event: into the stream, then to the interface."""
        self.heard_t = max(self.heard_t, e.t)
        self.emit([e])
        # audio the recogniser heard nothing in comes as an empty list: the robot asks again
        if e.source == Source.SPEECH and (e.data.get("nbest") or e.data.get("audio")):
            end = e.data.get("end")
            self.emit(self.interface.speech(e.t, e.data.get("speaker", self.user), [h for h, _ in e.data["nbest"]],
                                            float(end) if isinstance(end, (int, float)) else None))
        elif e.source == Source.PERCEPTION and e.cd is not None:
            meant = tuple((str(n), float(w)) for n, w in e.data.get("candidates", ()))
            self.emit(self.interface.percept(e.t, e.cd, meant))

    # -- time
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

    def settle(self, after_s: float = AFTER_S) -> float:
        """Time goes on until the last words' fusion window has closed and the robot has done
        every goal left, each given ``after_s`` seconds of work (a goal still unfinished then
        is dropped, with its event); the time then."""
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
        return t

    def finish(self, after_s: float = AFTER_S) -> float:
        """The user has stopped: :meth:`settle`, then the world model's facts as events; the
        end time."""
        t = self.settle(after_s)
        self.emit([Event(t, Source.WORLD, cd) for cd in self.body.world().facts()])
        return t

    def result(self, replay: ReplayResult | None = None) -> SessionResult:
        """The session so far, as a value."""
        return SessionResult(replay, tuple(self.events), self.interface, self.robot, self.last_t,
                             tuple(self.robot.dropped))


def live_session(house: House, user: str = "user", on_event: Callable[[Event], None] | None = None,
                 keep_events: bool = True, sim: Sim | None = None) -> Session:
    """A session from the scene's initial state, with ``user`` speaking (and, when the scene
    has an avatar for them, standing where they start); ``sim``: the house's simulation seen
    through a wrapper that watches it, if any."""
    house.reset(user)
    return Session(house, user, on_event, keep_events, sim)


def _moves(cd: CD, who: str) -> bool:
    return cd.primitive == "PTRANS" and cd.get("ACTOR") == who and cd.get("OBJECT") == who


def _nbest(text_or_nbest: str | Sequence[str]) -> list[str]:
    return [text_or_nbest] if isinstance(text_or_nbest, str) else list(text_or_nbest)


def run_session(house: House, trajectory: str | Path | Trajectory, on_event: Callable[[Event], None] | None = None,
                on_frame: Callable[[float], None] | None = None, keep_events: bool = True,
                sim: Sim | None = None, **replay_options: object) -> SessionResult:
    """Replay ``trajectory`` (a file, a bundled name or one in memory) in ``house``: understand
    it, plan, and let the robot act, as it goes."""
    if isinstance(trajectory, Trajectory):
        user = trajectory.header.user
    else:
        with open_trajectory(trajectory) as reader:
            user = reader.header.user
    holder: list[Session] = []

    def live() -> Session:
        if not holder:  # once the replay has reset the simulation
            holder.append(Session(house, user, on_event, keep_events, sim))
        return holder[0]

    def frame(t: float) -> None:
        live().frame(t)
        if on_frame:
            on_frame(t)

    result = replay(house, trajectory, on_event=lambda e: live().heard(e), on_frame=frame, sim=sim,
                    keep_events=keep_events, **replay_options)  # type: ignore[arg-type]
    live().finish()
    return live().result(result)


def say_session(house: House, hypotheses: str | Sequence[str], speaker: str = "user", context: str | None = None,
                on_event: Callable[[Event], None] | None = None, sim: Sim | None = None) -> SessionResult:
    """One utterance (a sentence or an N-best list) from the scene's initial state, carried out."""
    live = live_session(house, speaker, on_event, sim=sim)
    live.say(hypotheses, speaker, context)
    live.finish()
    return live.result()


def ask_after(house: House, trajectory: str | Path, questions: Sequence[str],
              speaker: str | None = None) -> tuple[Reply, ...]:
    """Replay ``trajectory`` silently, then put each question to the interface as it ended
    (asked by ``speaker``, by default the trajectory's user), answered at once; no robot
    acts on them."""
    with open_trajectory(trajectory) as reader:
        speaker = speaker or reader.header.user
    session = run_session(house, trajectory, keep_events=False)
    return tuple(answer(session.interface, session.end, speaker, q) for q in questions)


def answer(interface: Interface, t: float, speaker: str, question: str) -> Reply:
    """``question`` put to ``interface`` at ``t`` and answered at once: the words heard, the
    reading, the answer (what was said before says which thing "it" is, now)."""
    events = [heard_words(t, speaker, [question]), *interface.speech(t, speaker, [question])]
    return Reply(question, tuple(events + interface.finish(t)))


def heard_words(t: float, speaker: str, nbest: Sequence[str]) -> Event:
    """Typed or given words as the speech event a recogniser's would be (each hypothesis
    heard for sure, as text is), so every stream says what was said and by whom."""
    heard = speech_event(SpeechRecord(t, tuple((h, 1.0) for h in nbest)))
    return Event(heard.t, heard.source, None, heard.text, {**heard.data, "speaker": speaker})
