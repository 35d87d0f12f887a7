"""Partial observability (issue 14, part 3): the robot knows only what its camera saw, and
finding a thing is a search of the places such things are kept. Real PhysX and CLIPS.

The omniscient-robot mutant (a SimBody whose world() is the simulation's truth) fails
``test_a_thing_in_another_room_or_a_closed_cabinet_is_not_known_until_seen``."""

from __future__ import annotations

import math

import pytest

from virbot_vr.app.house import House
from virbot_vr.body.robot import Robot, SimBody, planner_for
from virbot_vr.core.beliefs import How
from virbot_vr.core.cd import parse
from virbot_vr.core.events import Event
from virbot_vr.language.understanding import Language


@pytest.fixture()
def robot(house: House, language: Language) -> Robot:
    house.sim.reset(60.0, "mother")
    return Robot(planner_for(house.scene, language.vocabulary), SimBody(house.sim))


def run(robot: Robot, goal: str, limit: float = 200.0) -> list[Event]:
    sim = robot.body.sim
    robot.submit(parse(goal), sim.t)
    events: list[Event] = []
    while robot.busy and sim.t < limit:
        sim.idle(1 / 60)
        events += robot.advance(sim.t, 1 / 60)
    return events


def test_a_thing_in_another_room_or_a_closed_cabinet_is_not_known_until_seen(robot: Robot) -> None:
    """From the bedroom the robot sees the book on the nightstand (when facing it) and not the
    keys in the living room; in the kitchen, not the milk behind the fridge's shut door until
    the door is open."""
    body, sim, scene = robot.body, robot.body.sim, robot.body.scene
    world = body.world()
    assert world.where("keys") is None and world.where("milk") is None and "keys" in world.unseen
    sim.set_robot(*scene.places["fridge"].xy, math.pi / 2)  # in the kitchen, facing the shut fridge
    world = body.world()
    assert world.where("milk") is None and "fridge" not in world.open
    assert world.where("keys") is None  # another room
    x, y = scene.places["fridge"].xy
    sim.set_robot(x, y - 0.9, math.pi / 2)  # backed off, as the robot does to pull the door
    for _ in range(120):
        sim.set_door("fridge", 1.5)
        sim.idle(1 / 60)
    sim.set_robot(x, y, math.pi / 2)
    world = body.world()
    assert world.where("milk") == "fridge" and "fridge" in world.open
    seen = body.beliefs.at["milk"]
    assert seen.how is How.SEEN and seen.t == sim.t


def test_find_the_keys_goes_and_finds_them(house: House) -> None:
    """The kitchen house: the keys lie on the living-room shelf, the robot starts in the bedroom.
    It looks on the nightstand first (personal things are kept there too), then the shelf."""
    session = house.say("robot find the keys", "mother")
    cds = [str(e.cd) for e in session.events if e.source == "planner" and e.cd is not None]
    assert "(ATTEND (ACTOR robot) (OBJECT eyes) (FROM NIL) (TO nightstand))" in cds
    assert "(ATTEND (ACTOR robot) (OBJECT eyes) (FROM NIL) (TO shelf))" in cds
    assert any(c.startswith("(PTRANS (ACTOR robot) (OBJECT robot)") for c in cds)
    said = [e.text for e in session.events if e.source == "say"]
    assert said == ["I found the keys on the shelf in the living room."]
    assert session.ok and session.world.where("keys") == "shelf"
    assert not any("NIL" in t or "?" in t for t in said)


def test_a_failed_search_says_where_it_looked(house: House) -> None:
    """Someone took the keys to the kitchen counter: the robot looks where keys are kept and
    says so, in words (no NIL, no variable names), and the goal fails."""
    session = house.session("mother")
    counter = house.scene.boxes["counter"]
    house.sim.move_object("keys", (counter.lo[0] + 0.1, (counter.lo[1] + counter.hi[1]) / 2, counter.hi[2] + 0.05))
    session.say("robot find the keys")
    said = [e.text for e in session.events if e.source == "say"]
    assert said == ["I looked on the nightstand in the bedroom and on the shelf in the living room "
                    "and did not find the keys."]
    assert not session.robot.results[-1].ok and session.robot.results[-1].status == "not-found"


def test_fetching_a_thing_not_believed_anywhere_searches_for_it(robot: Robot) -> None:
    """The milk is nowhere in the beliefs: the robot goes to the fridge (drinks are kept
    there), opens it, looks, and only then grasps."""
    events = run(robot, "(ATRANS (ACTOR robot) (OBJECT milk) (TO mother))")
    cds = [str(e.cd) for e in events if e.source == "planner" and e.cd is not None]
    i = cds.index("(PROPEL (ACTOR robot) (OBJECT fridge) (FROM robot-hand) (TO NIL) "
                  "(RESULT (STATE (OBJECT fridge) (VALUE open))))")
    assert cds[i + 1:i + 3] == ["(ATTEND (ACTOR robot) (OBJECT eyes) (FROM NIL) (TO fridge))",
                                "(GRASP (ACTOR robot) (OBJECT milk) (FROM fridge) (TO robot-hand))"]
    assert robot.results[-1].ok and robot.body.world().holder("milk") == "mother"


def test_a_search_limited_to_a_room_looks_only_there(robot: Robot) -> None:
    """(ATTEND ... (FROM bedroom) (TO keys)): the likely place first (the nightstand), then the
    rest of the bedroom, nothing outside it, then it says so."""
    events = run(robot, "(ATTEND (ACTOR robot) (OBJECT eyes) (FROM bedroom) (TO keys))")
    said = [e.text for e in events if e.source == "say"]
    assert said == ["I looked on the nightstand and the bed in the bedroom and did not find the keys."]


def test_the_same_command_gives_the_same_events(house: House) -> None:
    first = [e.line() for e in house.say("robot find the keys", "mother").events]
    assert first == [e.line() for e in house.say("robot find the keys", "mother").events]
