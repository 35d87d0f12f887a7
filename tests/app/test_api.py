"""The package-level API: the docs example runs and prints what it shows; a House reset is
the scene's initial state again (a reused House gives the events of a fresh one, byte for
byte); events carry a typed source; the exports resolve without starting the physics."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import virbot_vr as vr
from virbot_vr.core.events import json_line

ROOT = Path(__file__).resolve().parents[2]

EXAMPLE = [
    "understood: (ATRANS (ACTOR robot) (OBJECT milk) (FROM NIL) (TO mother))",
    "heard: 8.74 language (PTRANS (ACTOR robot) (OBJECT newspaper) (FROM NIL) (TO NIL))",
    "fused: 12.79 fusion (PTRANS (ACTOR robot) (OBJECT newspaper) (FROM NIL) (TO coffee-table)) "
    "(TO from pointing)",  # the robot has not seen the shelf: it searches for the newspaper
    "replay: 60 events, 54.17 s, ok",
    "world: newspaper at coffee-table in the living-room",
]


def test_the_docs_example_prints_what_it_shows() -> None:
    run = subprocess.run([sys.executable, str(ROOT / "docs" / "example.py")], capture_output=True, text=True,
                         cwd=ROOT, timeout=600)
    assert run.returncode == 0, run.stderr
    out = run.stdout.splitlines()
    assert out[:5] == EXAMPLE
    # the answer's wording belongs to the answering code; its CD and basis are the world's
    assert out[5].startswith("answer: ") and out[5].endswith("(LOC (OBJECT newspaper) (AT father))  [world]")
    assert out[6:] == ["say: 14.77 planner goal done: arrived | ok"]


def _stream(result: vr.SessionResult) -> str:
    return "".join(json_line(e) for e in result.events)


def _state(house: vr.House) -> tuple:
    """What the simulation shows: every thing's pose, the doors, the robot, what is held."""
    sim = house.sim
    poses = tuple((n, tuple(np.round(sim.object_pose(n).p, 6))) for n in sorted(sim.scene.objects))
    doors = tuple(sorted((n, round(a, 6)) for n, a in sim.door_angles().items()))
    return poses, doors, tuple(np.round(sim.robot_pose.p, 6)), sim.robot_holds, dict(sim.given)


def test_reset_gives_a_used_house_the_events_of_a_fresh_one() -> None:
    command = "robot bring me the milk"
    house = vr.House()
    first = house.say(command, speaker="mother")
    house.say("put the bread in the fridge", speaker="mother")  # moves things, opens a door, blocks nothing back
    assert house.sim.robot_holds or house.sim.given or _state(house)[1]
    house.reset()
    fresh = vr.House()
    fresh.reset()
    assert _state(house) == _state(fresh)
    again = house.say(command, speaker="mother")
    assert _stream(again) == _stream(first) == _stream(fresh.say(command, speaker="mother"))
    assert again.ok and again.world.holder("milk") == "mother"


def test_a_session_takes_steps_on_one_clock_and_answers_from_what_it_did(house: vr.House) -> None:
    session = house.session("mother")
    went = session.say("robot bring me the milk")
    assert went[-1].source == vr.Source.PLANNER and went[-1].text.startswith("goal done")
    reply = session.ask("who has the milk")
    assert reply.answered and "(POSSESS (OBJECT mother) (VALUE milk))" in reply.lines()[1]
    session.say("robot go to the kitchen")
    session.finish()
    result = session.result()
    assert result.ok and len(result.robot.results) == 2
    assert all(a.t <= b.t for a, b in zip(result.events, result.events[1:], strict=False))
    assert result.events[-1].source == vr.Source.WORLD


def test_understand_reads_words_in_a_scripts_context_without_the_physics() -> None:
    house = vr.House()
    choice = house.understand(["robot bring the mail", "robot bring the milk"], speaker="mother",
                              context="making-breakfast")
    assert [str(cd) for cd in choice.cds] == ["(ATRANS (ACTOR robot) (OBJECT milk) (FROM NIL) (TO mother))"]
    assert "sim" not in vars(house) and "planner" not in vars(house)  # nothing built it needs not
    with pytest.raises(vr.VirbotError, match="unknown script 'cooking'"):
        house.understand("robot bring the milk", context="cooking")


def test_a_question_in_the_initial_state_is_answered_and_nothing_moves(house: vr.House) -> None:
    (reply,) = house.ask("where is the newspaper", speaker="mother")
    # answered from the robot's beliefs: from the bedroom it has not seen the living room's shelf
    assert reply.answered and reply.lines()[1].startswith("I have not seen the newspaper yet; it is usually on")
    (nonsense,) = house.ask("blah blah")
    assert not nonsense.answered and nonsense.lines()[1].endswith("[not answered]") and "(SPEAK" in nonsense.lines()[1]


def test_event_sources_are_typed_and_written_as_their_words() -> None:
    e = vr.Event(1.5, "planner", vr.parse("(PTRANS (ACTOR robot) (OBJECT robot) (TO kitchen))"), "goal")
    assert e.source is vr.Source.PLANNER and e.source == "planner"
    assert e.line() == "1.50 planner (PTRANS (ACTOR robot) (OBJECT robot) (TO kitchen)) goal"
    assert json_line(e) == '{"cd":"(PTRANS (ACTOR robot) (OBJECT robot) (TO kitchen))","source":"planner",' \
                           '"t":1.5,"text":"goal"}\n'
    assert vr.Event(0.0, vr.Source.SAY) == vr.Event(0.0, "say")
    with pytest.raises(ValueError, match="'planer' is not a valid Source"):
        vr.Event(0.0, "planer")


def test_the_exports_resolve_and_importing_the_package_starts_nothing() -> None:
    assert all(getattr(vr, name) is not None for name in vr.__all__)
    with pytest.raises(AttributeError):
        vr.Nothing  # noqa: B018
    code = "import sys, virbot_vr; virbot_vr.CD; virbot_vr.Event; print('sapien' in sys.modules)"
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert run.stdout.strip() == "False", run.stderr
