"""The robot at work in an imported arena (Tlalpan2026): the real pipeline, language, fusion,
the CLIPS planner, the Dijkstra movements planner and SAPIEN physics, no mocks. The scene's
scripts are its own (none: the kitchen's breakfast is not read with the arena's words), the
user (the operator) stands at the entrance, and the kitchen keeps every script it had."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from virbot_vr.app.house import House
from virbot_vr.cli import main
from virbot_vr.core.errors import VirbotError
from virbot_vr.core.events import Source
from virbot_vr.mind.scripts import load_scripts


@pytest.fixture(scope="module")
def folder(tlalpan: Path) -> Path:
    return tlalpan


@pytest.fixture(scope="module")
def arena(folder: Path) -> House:
    return House(str(folder))


def _texts(events: object, source: str) -> list[str]:
    return [e.line().split(" ", 2)[2] for e in events if e.source == source]  # type: ignore[attr-defined]


def test_the_robot_goes_to_a_location_and_stops_within_its_radius(arena: House) -> None:
    result = arena.say("go to the workbench")
    assert result.ok and result.world.at["robot"] == "workbench"
    path = next(e.data["path"] for e in result.events if "path" in e.data)
    assert path == ["dining-room", "door-garage-dining-room", "garage", "workbench"]
    stop = arena.scene.places["workbench"]
    x, y = arena.sim.robot_pose.p[:2]
    assert math.dist((x, y), stop.xy) <= stop.radius
    assert arena.scene.room_at(x, y) == "garage"


def test_a_bring_hands_the_thing_to_the_user_at_the_entrance(arena: House) -> None:
    assert arena.scene.start["user"].at == "front-door"  # the operator waits at the arena's entrance
    result = arena.say("bring me the hammer from the workbench")
    planner = _texts(result.events, Source.PLANNER)
    assert "(GRASP (ACTOR robot) (OBJECT hammer) (FROM workbench) (TO robot-hand))" in planner
    assert "(ATRANS (ACTOR robot) (OBJECT hammer) (FROM robot) (TO user))" in planner
    assert _texts(result.events, Source.SAY) == ['(SPEAK (ACTOR robot) (OBJECT "Here is the hammer.")) '
                                                 'Here is the hammer.']
    assert "(POSSESS (OBJECT user) (VALUE hammer))" in _texts(result.events, Source.WORLD)
    assert result.ok and result.world.at["hammer"] == "user" and arena.sim.given == {"hammer": "user"}
    assert result.world.at["robot"] == "front-door"


def test_a_put_leaves_the_thing_on_the_furniture(arena: House) -> None:
    result = arena.say("put the mug on the sideboard")
    assert result.ok and result.world.at["mug"] == "sideboard"
    assert arena.scene.support_at(arena.sim.object_pose("mug").p) == "sideboard"  # the physics agrees


@pytest.mark.parametrize("command, word", [("go to the kitchen", "kitchen"),
                                           ("bring me the hammer from the dishwasher", "dishwasher")])
def test_a_place_of_another_arena_is_refused_with_one_reason(arena: House, command: str, word: str) -> None:
    result = arena.say(command)  # Eindhoven2024's kitchen and dishwasher
    assert not result.ok and not result.robot.results
    (refusal,) = [e for e in result.events if e.source not in (Source.SPEECH, Source.WORLD)]
    assert refusal.cd is not None and refusal.cd.primitive == "SPEAK"
    assert str(refusal.cd.get("OBJECT")) == f"\"Sorry, I do not know what '{word}' is.\""


def test_the_cli_acts_in_the_arena(folder: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["say", "--scene", str(folder), "go to the front door"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert any(o.endswith("planner goal done: arrived") for o in out)
    assert "5.57 world (LOC (OBJECT robot) (AT front-door))" in out
    assert main(["say", "--scene", str(folder), "go to the kitchen"]) == 1
    out = capsys.readouterr().out.splitlines()
    assert out[1] == ("0.00 language (SPEAK (ACTOR robot) (OBJECT \"Sorry, I do not know what 'kitchen' is.\") "
                      "(TO user)) none of the hypotheses makes sense")
    assert main(["say", "--scene", str(folder), "--speaker", "mother", "go to the patio"]) == 2
    assert "unknown person 'mother' (people: ximena" in capsys.readouterr().err


def test_the_scripts_are_the_scenes(arena: House, folder: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert arena.scripts == {} and arena.scene.scripts == ()
    with pytest.raises(VirbotError, match="unknown script 'making-breakfast' .*the scene names no scripts"):
        arena.understand("bring me the mug", context="making-breakfast")
    kitchen = House()
    assert list(kitchen.scripts) == list(load_scripts(kitchen.language))  # all four, in the order they were
    # an arena naming a kitchen script is one line at its scene.toml, saying which script and why
    text = (folder / "scene.toml").read_text()
    bad = folder.parent / "bad"
    bad.mkdir(exist_ok=True)
    (bad / "vocabulary.toml").write_text((folder / "vocabulary.toml").read_text())
    (bad / "scene.toml").write_text(text.replace("scripts = []", 'scripts = ["having-breakfast"]'))
    with pytest.raises(VirbotError, match=r"bad/scene.toml: names script 'having-breakfast', whose words .*"
                                          r"having-breakfast.cd:\d+: unknown category 'food'"):
        assert House(str(bad)).scripts is None
    (bad / "scene.toml").write_text(text.replace("scripts = []", 'scripts = ["having-brekfast"]'))
    assert main(["say", "--scene", str(bad), "go to the patio"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "scene.toml:9: unknown script 'having-brekfast' (scripts_cd/ has:" in err
