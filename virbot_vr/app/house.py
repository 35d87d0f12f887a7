"""The House: one scene with everything that works in it, built once and reset cheaply.

A House owns what is slow to build and safe to reuse: the scene and its SAPIEN simulation,
the robot's floor map, the fusion and planner rule engines (each a CLIPS process), the
scripts, the language and, only when speech is decoded, the recogniser. Each part is built
the first time it is needed, so reading a sentence never starts the physics. ``reset()``
puts the simulation and the planner back to the scene's initial state (ManiSkill style:
build once, reset for each episode); every ``say``, ``replay`` and ``session`` starts from
there, so the same words give the same events in a fresh House or in one used all day.

    >>> house = House()
    >>> house.understand("robot bring me the milk", speaker="mother").cds
    >>> house.say("robot go to the kitchen").ok
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING

from ..body.robot import FloorMap, planner_for
from ..core.errors import VirbotError
from ..core.events import Event
from ..core.vocabulary import MOVABLE
from ..house.loader import has_scene_file, load_scene
from ..house.scene import Scene
from ..house.sim import Sim
from ..house.trajectory import Trajectory, open_trajectory
from ..language.understanding import Choice, Language, load_language
from ..mind.fusion import Fusion
from ..mind.planner import Planner
from ..mind.scripts import Script, context_for, load_scripts
from . import replay as _replay
from .replay import ReplayResult, Shot
from .session import RATE_HZ, Reply, Session, SessionResult, ask_after, live_session, run_session, say_session

if TYPE_CHECKING:
    from ..speech.recogniser import Recogniser


class House:
    """One scene and the parts that act in it; one session at a time (they share the
    simulation and the planner)."""

    def __init__(self, scene: str = "kitchen", *, visual: bool = False, shader: str = "default") -> None:
        """``scene``: a bundled scene's name or a scene folder (an imported arena). ``visual``:
        build the simulation with a renderer (snapshots, the demo's pictures; an error when no
        device can render), else physics only."""
        self.name = scene
        self.visual = visual
        self.shader = shader
        self.language: Language = load_language(scene)
        """The scene's vocabulary and lexicon."""
        self._recognisers: dict[tuple[bool, bool], Recogniser] = {}

    @classmethod
    def for_trajectory(cls, trajectory: str | Path | Trajectory, *, visual: bool = False,
                       shader: str = "default") -> House:
        """A House for the scene a trajectory was recorded in."""
        if isinstance(trajectory, Trajectory):
            return cls(trajectory.header.scene, visual=visual, shader=shader)
        with open_trajectory(trajectory) as reader:
            return cls(reader.header.scene, visual=visual, shader=shader)

    # -- the parts, each built when first needed
    @cached_property
    def scene(self) -> Scene:
        return load_scene(self.name)

    @cached_property
    def sim(self) -> Sim:
        vocabulary = self.language.vocabulary
        return Sim(self.scene, visual=self.visual, shader=self.shader,
                   movable=(n for n in self.scene.furniture if vocabulary.in_category(n, MOVABLE)))

    @cached_property
    def floor(self) -> FloorMap:
        """The occupancy grid the robot's base plans detours on (walls and the furniture where
        the scene stands it; furniture pushed elsewhere is met by the base's rays)."""
        return FloorMap(self.scene)

    @cached_property
    def scripts(self) -> dict[str, Script]:
        """The Schank scripts the scene names (scene.toml's ``scripts``), read with its words;
        none for a scene of words alone (no scene.toml)."""
        if not has_scene_file(self.name):
            return {}
        return load_scripts(self.language, names=self.scene.scripts, named_by=self.scene.source)

    @cached_property
    def fusion(self) -> Fusion:
        """The fusion rules' engine: it resets itself for every command."""
        return Fusion(self.language.vocabulary)

    @cached_property
    def planner(self) -> Planner:
        """The actions planner's engine over the scene's place graph (reset per session)."""
        return planner_for(self.scene, self.language.vocabulary)

    def recogniser(self, open_vocabulary: bool = False, adapted: bool = True) -> Recogniser:
        """The pocketsphinx recogniser for the scene's grammar (or the open language model),
        built on first use: its decoder takes a while to start, and speech is optional."""
        key = (open_vocabulary, adapted)
        if key not in self._recognisers:
            from ..speech.recogniser import Recogniser

            self._recognisers[key] = Recogniser(self.language, self.name, open_vocabulary=open_vocabulary,
                                                adapted=adapted)
        return self._recognisers[key]

    def script(self, name: str) -> Script:
        """A script by name (``making-breakfast``); an unknown name is a VirbotError naming them all."""
        return context_for(name, self.language, scripts=self.scripts).script  # type: ignore[return-value]

    # -- state
    def reset(self, user: str = "", rate_hz: float = RATE_HZ) -> None:
        """Back to the scene's initial state: every thing, door and person where the scene
        puts them (``user``'s avatar too, when the scene has one), the robot at its start,
        the planner counting goals afresh. Nothing is rebuilt."""
        self.sim.reset(rate_hz, user if user in self.scene.people else "")
        self.planner.reset()

    # -- the API
    def understand(self, text_or_nbest: str | Sequence[str], speaker: str = "user",
                   context: str | None = None) -> Choice:
        """Words to CDs, nothing carried out: the first hypothesis of an N-best list (best
        first) that makes sense, read in ``context``'s script when named. ``Choice.cds`` is
        what was understood (the robot's request to repeat when nothing was)."""
        nbest = [text_or_nbest] if isinstance(text_or_nbest, str) else list(text_or_nbest)
        accept = context_for(context, self.language, scripts=self.scripts) if context and context != "none" else None
        return self.language.choose(nbest, speaker, accept)

    def session(self, user: str = "user", on_event: Callable[[Event], None] | None = None,
                keep_events: bool = True) -> Session:
        """A session from the scene's initial state, for many steps: ``say``, ``ask``, ``idle``,
        then ``finish`` and ``result``. ``user`` stands where the scene starts them."""
        return live_session(self, user, on_event, keep_events)

    def say(self, text_or_nbest: str | Sequence[str], speaker: str = "user", context: str | None = None,
            on_event: Callable[[Event], None] | None = None, sim: Sim | None = None) -> SessionResult:
        """One utterance from the scene's initial state, understood, fused, planned and
        carried out by the robot; the events (``world`` facts last) and how it ended.
        ``sim``: the house's simulation seen through a wrapper that watches it, if any."""
        return say_session(self, text_or_nbest, speaker, context, on_event, sim)

    def ask(self, question: str | Sequence[str], speaker: str | None = None,
            trajectory: str | Path | None = None) -> tuple[Reply, ...]:
        """Questions (where is, who has, what is X doing, did X ...) answered in the scene's
        initial state, or as a replayed ``trajectory`` left the house (asked then by its user
        unless ``speaker`` says otherwise); one Reply each. Nothing is carried out."""
        questions = [question] if isinstance(question, str) else list(question)
        if trajectory is not None:
            return ask_after(self, trajectory, questions, speaker)
        live = live_session(self, speaker or "user")
        return tuple(live.ask(q) for q in questions)

    def replay(self, trajectory: str | Path | Trajectory, *, on_event: Callable[[Event], None] | None = None,
               on_frame: Callable[[float], None] | None = None, keep_events: bool = True,
               snapshots: Path | None = None, every: float = 1.0, camera: str = "kitchen",
               size: tuple[int, int] = (640, 480), sim: Sim | None = None) -> SessionResult:
        """A recorded user (a .jsonl file, a bundled name or one in memory: a user simulator's
        for an imported arena, say) replayed in the house: perceived,
        understood, planned and carried out by the robot as it goes; pictures into
        ``snapshots`` every ``every`` seconds (a ``visual`` House). ``sim``: the house's
        simulation seen through a wrapper that watches it (the plots' sampler), if any."""
        return run_session(self, trajectory, on_event, on_frame, keep_events, sim=sim, snapshots=snapshots,
                           every=every, camera=camera, size=size)

    def perceive(self, trajectory: str | Path | Trajectory, *, until: float | None = None,
                 on_event: Callable[[Event], None] | None = None) -> ReplayResult:
        """Only the perception side of a replay: the avatar driven, what it did seen and
        heard; no interface, no robot. Stops after ``until`` seconds."""
        return _replay.replay(self, trajectory, on_event=on_event, until=until)

    def snapshot(self, out: Path, trajectory: str | Path | None = None, at: float | None = None,
                 camera: str | None = None, size: tuple[int, int] = (640, 480)) -> Path:
        """A picture from a named camera (default: the scene's first fixed one) into ``out``
        (a ``visual`` House): the scene's start, or ``at`` seconds into a trajectory."""
        if not self.visual:
            raise VirbotError("a snapshot needs a House built with visual=True")
        if camera is None:
            camera = self.first_camera
        return _replay.snapshot(self, out, trajectory, at, camera, size)

    def snapshots(self, shots: Sequence[Shot], trajectory: str | Path | None = None,
                  size: tuple[int, int] = (640, 480)) -> list[Path]:
        """Many pictures from one build and one replay (a :class:`Shot` each: a camera, a time
        into ``trajectory``, a file); the files, in the order asked."""
        if not self.visual:
            raise VirbotError("a snapshot needs a House built with visual=True")
        return _replay.snapshots(self, shots, trajectory, size)

    @property
    def first_camera(self) -> str:
        """The scene's first fixed camera (the robot's when it has none)."""
        return next((n for n, c in self.scene.cameras.items() if not c.mount), "robot")
