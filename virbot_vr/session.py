"""A whole session: a trajectory replayed in the simulation, with the human/robot interface
listening. Perception and speech events go in; language, fusion, script and answer events
come out on the same stream, in time order."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from .events import Event
from .interface import Interface
from .language import load_language
from .replay import ReplayResult, replay
from .scene import Scene
from .world import WorldState


def initial_world(scene: Scene) -> WorldState:
    """The scene's start as a world state: objects on or in their furniture, agents where
    the scene's start puts them."""
    at = {name: p.support for name, p in scene.objects.items() if p.support}
    at.update({agent: s.at for agent, s in scene.start.items()})
    room_of = {name: p.room for name, p in scene.furniture.items()}
    room_of.update({r.name: r.name for r in scene.rooms})
    return WorldState(at=at, room_of=room_of, agents=frozenset(scene.start))


@dataclass(frozen=True)
class Session:
    replay: ReplayResult
    events: tuple[Event, ...]
    interface: Interface


def run_session(trajectory: str | Path, on_event: Callable[[Event], None] | None = None,
                on_frame: Callable[[float], None] | None = None, **replay_options: object) -> Session:
    """Replay ``trajectory`` and understand it as it goes."""
    from .replay import shared_sim  # the simulation is built once per process

    events: list[Event] = []
    holder: dict[str, Interface] = {}

    def emit(e: Event) -> None:
        events.append(e)
        if on_event:
            on_event(e)

    def interface() -> Interface:
        if "i" not in holder:
            sim = replay_options.get("sim") or shared_sim()
            holder["i"] = Interface.create(load_language(), initial_world(sim.scene))  # type: ignore[union-attr]
        return holder["i"]

    def heard(e: Event) -> None:
        emit(e)
        if e.source == "speech" and e.data.get("nbest"):
            out = interface().speech(e.t, e.data.get("speaker", _user[0]), [h for h, _ in e.data["nbest"]])
        elif e.source == "perception" and e.cd is not None:
            out = interface().percept(e.t, e.cd)
        else:
            out = []
        for x in out:
            emit(x)

    def frame(t: float) -> None:
        for x in interface().tick(t):
            emit(x)
        if on_frame:
            on_frame(t)

    from .trajectory import open_trajectory

    with open_trajectory(trajectory) as reader:
        _user = [reader.header.user]
    result = replay(trajectory, on_event=heard, on_frame=frame, **replay_options)  # type: ignore[arg-type]
    for x in interface().finish(result.duration):
        emit(x)
    return Session(result, tuple(events), interface())
