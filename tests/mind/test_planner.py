"""The planner subsystem: the paper's two examples as exact CD sequences, Dijkstra paths equal
to networkx's, failures that are said and recovered, and the world as the simulation shows it."""

from __future__ import annotations

import re

import networkx as nx
import numpy as np
import pytest

from virbot_vr.app.house import House
from virbot_vr.body.robot import Robot, SimBody, planner_for
from virbot_vr.cli import main
from virbot_vr.core.cd import parse
from virbot_vr.core.events import Event
from virbot_vr.language.understanding import Language


@pytest.fixture()
def robot(house: House, language: Language) -> Robot:
    sim = house.sim
    sim.reset(60.0, "mother")
    return Robot(planner_for(sim.scene, language.vocabulary), SimBody(sim))


def run(robot: Robot, goal: str, limit: float = 200.0) -> list[Event]:
    sim = robot.body.sim
    robot.submit(parse(goal), sim.t)
    events: list[Event] = []
    while robot.busy and sim.t < limit:
        sim.idle(1 / 60)
        events += robot.advance(sim.t, 1 / 60)
    return events


def planned(events: list[Event]) -> list[str]:
    return [str(e.cd) if e.cd is not None else e.text for e in events if e.source in ("planner", "say")]


def legs(path: list[str]) -> list[str]:
    return [f"(PTRANS (ACTOR robot) (OBJECT robot) (FROM {a}) (TO {b}))" for a, b in zip(path, path[1:])]


def test_robot_go_to_the_kitchen(robot: Robot) -> None:
    graph = robot.body.scene.graph
    best = nx.shortest_path(graph, "bedroom", "kitchen", weight="length")
    events = run(robot, "(PTRANS (ACTOR robot) (OBJECT robot) (FROM bedroom) (TO kitchen))")
    assert planned(events) == [
        "(PTRANS (ACTOR robot) (OBJECT robot) (FROM bedroom) (TO kitchen))",
        "(MOVEMENTS-PLANNER get-best-global-path bedroom to kitchen)",
        f"(best-global-path {' '.join(best)})",
        *legs(best),
        "goal done: arrived"]
    assert best == ["bedroom", "door-dining-bed", "dining-room", "door-kitchen-dining", "kitchen"]
    # the simulation has the robot there, not just the facts
    kitchen = robot.body.scene.places["kitchen"].xy
    assert np.allclose(robot.body.sim.robot_pose.p[:2], kitchen, atol=0.01)
    assert robot.body.world().at["robot"] == "kitchen"


def test_robot_give_the_newspaper_to_the_father(robot: Robot) -> None:
    scene = robot.body.scene
    to_paper = nx.shortest_path(scene.graph, "bedroom", "shelf", weight="length")
    to_father = nx.shortest_path(scene.graph, "shelf", "sofa", weight="length")
    events = run(robot, "(ATRANS (ACTOR robot) (OBJECT newspaper) (TO father) (FROM shelf))")
    assert planned(events) == [
        "(ATRANS (ACTOR robot) (OBJECT newspaper) (TO father) (FROM shelf))",
        "(MOVEMENTS-PLANNER get-best-global-path bedroom to shelf)",
        f"(best-global-path {' '.join(to_paper)})",
        *legs(to_paper),
        "(GRASP (ACTOR robot) (OBJECT newspaper) (FROM shelf) (TO robot-hand))",
        "(MOVEMENTS-PLANNER get-best-global-path shelf to sofa)",
        f"(best-global-path {' '.join(to_father)})",
        *legs(to_father),
        "(ATRANS (ACTOR robot) (OBJECT newspaper) (FROM robot) (TO father))",
        '(SPEAK (ACTOR robot) (OBJECT "Here is the newspaper."))',
        "goal done: delivered"]
    world = robot.body.world()
    assert world.holder("newspaper") == "father" and world.at["robot"] == "sofa"
    assert "(POSSESS (OBJECT father) (VALUE newspaper))" in [str(f) for f in world.facts()]
    paper = robot.body.sim.object_pose("newspaper").p
    assert np.linalg.norm(np.subtract(paper[:2], scene.places["sofa"].xy)) < 0.05  # in his hands


def test_closed_fridge_is_opened_before_taking_the_milk(robot: Robot) -> None:
    events = run(robot, "(ATRANS (ACTOR robot) (OBJECT milk) (TO mother))")
    cds = planned(events)
    door = ("(PROPEL (ACTOR robot) (OBJECT fridge) (FROM robot-hand) (TO NIL) "
            "(RESULT (STATE (OBJECT fridge) (VALUE {}))))")
    opened = cds.index(door.format("open"))
    # not seen through the shut door: opened, looked in, taken, and closed again
    assert cds[opened + 1:opened + 4] == ["(ATTEND (ACTOR robot) (OBJECT eyes) (FROM NIL) (TO fridge))",
                                          "(GRASP (ACTOR robot) (OBJECT milk) (FROM fridge) (TO robot-hand))",
                                          door.format("closed")]
    assert robot.body.sim.door_angles()["fridge"] < 0.1  # the door really swung back (against the base)
    assert robot.body.world().holder("milk") == "mother"


def test_put_the_newspaper_on_the_coffee_table(robot: Robot) -> None:
    events = run(robot, "(PTRANS (ACTOR robot) (OBJECT newspaper) (TO coffee-table))")
    assert planned(events)[-2:] == ["(PTRANS (ACTOR robot) (OBJECT newspaper) (FROM robot-hand) (TO coffee-table))",
                                    "goal done: placed"]
    sim = robot.body.sim
    for _ in range(120):  # let it settle
        sim.idle(1 / 60)
    assert robot.body.scene.support_at(sim.object_pose("newspaper").p) == "coffee-table"


def test_not_where_believed_is_said_and_replanned(robot: Robot) -> None:
    """The robot was told the newspaper is on the shelf; someone moved it to the coffee
    table. Coming into the living room the robot sees it there and goes there instead."""
    sim = robot.body.sim
    robot.submit(parse("(ATRANS (ACTOR robot) (OBJECT newspaper) (FROM shelf) (TO father))"), sim.t)
    events = robot.advance(sim.t, 0.0)
    table = robot.body.scene.boxes["coffee-table"]
    sim.move_object("newspaper", ((table.lo[0] + table.hi[0]) / 2, (table.lo[1] + table.hi[1]) / 2, table.hi[2] + 0.05))
    while robot.busy and sim.t < 200:
        sim.idle(1 / 60)
        events += robot.advance(sim.t, 1 / 60)
    said = [e.text for e in events if e.source == "say"]
    assert said[0] == "The newspaper is not at the shelf; I saw it at the coffee table."
    assert said[-1] == "Here is the newspaper."
    cds = planned(events)
    assert "(GRASP (ACTOR robot) (OBJECT newspaper) (FROM coffee-table) (TO robot-hand))" in cds
    assert robot.results[-1].ok and robot.body.world().holder("newspaper") == "father"


def test_blocked_way_is_said_and_a_detour_taken(robot: Robot) -> None:
    """Boxes across the dining room's door to the kitchen: no way through, even round them;
    the robot says so and goes round by the hallway."""
    door = robot.body.scene.places["door-kitchen-dining"].xy
    for box, dy in (("cereal", -0.35), ("coffee", 0.0), ("juice", 0.35)):
        robot.body.sim.move_object(box, (door[0], door[1] + dy, 0.2))  # in the door gap
    events = run(robot, "(PTRANS (ACTOR robot) (OBJECT robot) (TO kitchen))", limit=300)
    said = [e.text for e in events if e.source == "say"]
    assert any("is blocked; I will go around" in s for s in said)
    assert robot.results[-1].ok and robot.body.world().at["robot"] == "kitchen"
    paths = [e.data["path"] for e in events if "path" in e.data]
    assert len(paths) == 2 and "hallway" in paths[1]


def test_nobody_to_give_to_is_said(robot: Robot) -> None:
    events = run(robot, "(ATRANS (ACTOR robot) (OBJECT keys) (TO john))")
    said = [e.text for e in events if e.source == "say"]
    assert said == ["I cannot find John to give the keys to. I will keep it."]
    assert not robot.results[-1].ok and robot.body.world().holder("keys") == "robot"


UNSEEN = "I have not seen the newspaper yet; it is usually on the coffee table, on the nightstand or on the shelf"
"""What the robot says of the newspaper before it has seen it: where newspapers are kept."""


def test_where_is_answered_from_the_world_model(robot: Robot) -> None:
    """From the robot's beliefs: unknown until it has seen the shelf."""
    events = run(robot, "(LOC (OBJECT newspaper) (AT ?))")
    assert [e.text for e in events if e.source == "say"] == [UNSEEN + "."]
    robot.body.sim.set_robot(*robot.body.scene.places["shelf"].xy, np.pi / 2)  # at the shelf, facing it
    robot.body.world()
    events = run(robot, "(LOC (OBJECT newspaper) (AT ?))")
    assert [e.text for e in events if e.source == "say"] == ["The newspaper is on the shelf in the living room."]


def test_follow_the_father(robot: Robot) -> None:
    events = run(robot, "(PTRANS (ACTOR robot) (OBJECT robot) (TO father))")
    assert planned(events)[-1] == "goal done: arrived" and robot.body.world().at["robot"] == "sofa"


def test_say_prints_the_whole_loop(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["say", "--speaker", "mother", "Robot, give the newspaper to the Father"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[2] == "0.00 language (ATRANS (ACTOR robot) (OBJECT newspaper) (FROM NIL) (TO father))"
    assert any(line.endswith("say (SPEAK (ACTOR robot) (OBJECT \"Here is the newspaper.\")) Here is the newspaper.")
               for line in out)
    assert out[-1].endswith("world (LOC (OBJECT robot) (AT sofa))")  # sorted; the kitchen's things unseen
    assert any(line.endswith("world (POSSESS (OBJECT father) (VALUE newspaper))") for line in out)


def test_say_deictic_without_gesture_asks(house: House, capsys: pytest.CaptureFixture[str]) -> None:
    session = house.say(["put that there"], "mother")
    asks = [e for e in session.events if e.source == "fusion"]
    assert asks and asks[0].cd.primitive == "SPEAK" and not session.robot.results


def test_the_robot_backs_off_to_open_the_cupboard_and_brings_the_cereal(house: House) -> None:
    """The cupboard's door swings out over the robot's stop: pulled from there, it hit the
    robot at 30 degrees, and the robot opened it again and again for minutes."""
    session = house.say(["get me the cereal"], "mother")
    robot = [e.text for e in session.events if e.source == "robot"]
    assert robot.count("(open cupboard robot-hand cupboard)") == 1
    assert session.robot.results and all(r.ok for r in session.robot.results)
    assert "(hand-over cereal robot mother)" in robot


def test_a_thing_brought_to_a_room_is_put_down_on_its_floor(house: House) -> None:
    session = house.say(["robot bring the milk to the kitchen"], "father")
    assert session.robot.results and all(r.ok for r in session.robot.results)
    assert "(LOC (OBJECT milk) (AT kitchen))" in [str(e.cd) for e in session.events if e.source == "world"]


def test_an_obstacle_in_a_room_is_driven_around(robot: Robot) -> None:
    """A box dropped halfway along a leg: the finer path inside the room goes round it."""
    scene = robot.body.scene
    a, b = scene.places["dining-room"].xy, scene.places["door-kitchen-dining"].xy
    box = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2, 0.2)
    robot.body.sim.move_object("cereal", box)
    events = run(robot, "(PTRANS (ACTOR robot) (OBJECT robot) (TO kitchen))")
    moves = [e.text for e in events if e.source == "robot"]
    assert "(move robot dining-room door-kitchen-dining) around an obstacle" in " ".join(moves)
    assert robot.results[-1].ok and robot.body.world().at["robot"] == "kitchen"
    rest = robot.body.sim.object_pose("cereal").p
    assert abs(rest[0] - box[0]) < 0.05 and abs(rest[1] - box[1]) < 0.05  # not pushed aside


def test_virbot_eval_planning_prints_its_figures(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["eval", "planning", "--repeat", "3"]) == 0
    out = capsys.readouterr().out
    assert "target 20 ms: met" in out and "10000 places" in out


def test_say_speaks_the_robots_replies_with_espeak(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:
    import wave

    assert main(["say", "--audio", str(tmp_path), "Robot, give the newspaper to the Father"]) == 0
    (wav,) = sorted(tmp_path.glob("*.wav"))
    with wave.open(str(wav)) as w:
        assert w.getnframes() / w.getframerate() > 0.5  # "Here is the newspaper." takes a while to say


def test_say_exits_0_for_a_question_answered_and_1_for_words_not_understood(capsys) -> None:
    from virbot_vr.cli import main

    assert main(["say", "where is the newspaper"]) == 0
    assert "answer " + UNSEEN in capsys.readouterr().out  # not seen yet
    assert main(["say", "blah blah"]) == 1


def test_putting_a_thing_in_the_fridge_opens_it_and_sets_it_on_a_shelf(house: House) -> None:
    session = house.say(["put the bread in the fridge"], "mother")
    robot = [e.text for e in session.events if e.source == "robot"]
    assert robot[-3:] == ["(open fridge robot-hand fridge)", "(place bread robot fridge)",
                          "(close fridge robot-hand fridge)"]  # and shut again: it opened it for this
    assert session.robot.results and all(r.ok for r in session.robot.results)
    sim = house.sim
    bread = sim.object_pose("bread").p
    assert sim.scene.support_at(bread) == "fridge" and bread[2] < 1.5  # on a shelf, not on top of the fridge


def test_a_thing_beyond_reach_from_the_stop_is_fetched_from_its_side(house: House) -> None:
    """The knife lies on the far side of the kitchen table, 1.39 m from its stop (reach 1.1 m);
    the eggs 1.12 m back in the fridge, and they are plural."""
    eggs = house.say(["bring me the eggs"], "mother")
    assert [e.text for e in eggs.events if e.source == "say"][-1] == "Here are the eggs."
    session = house.say(["grasp the knife"], "mother")
    assert session.robot.results and all(r.ok for r in session.robot.results)
    sim = house.sim
    assert sim.robot_holds == "knife"


def test_a_thing_put_down_keeps_clear_of_what_is_there(house: House) -> None:
    """The glass went where the plate stood and knocked it off the counter."""
    session = house.say(["put the plate on the counter and then put the glass on the counter"], "mother")
    assert len(session.robot.results) == 2 and all(r.ok for r in session.robot.results)
    world = [str(e.cd) for e in session.events if e.source == "world"]
    assert "(LOC (OBJECT plate) (AT counter))" in world and "(LOC (OBJECT glass) (AT counter))" in world


def test_an_answer_the_robot_cannot_work_out_says_why_not_a_question_mark(house: House) -> None:
    """The kitchen has no quiz list to answer from."""
    session = house.say(["answer the question of the father"], "mother")
    said = [e.text for e in session.events if e.source == "say"]
    assert said == ["Sorry, I cannot answer quiz questions: I know nothing to answer them from."]
    assert not session.ok and session.robot.results[-1].status == "no-answer"


def test_the_time_and_the_day_come_from_the_robot_s_clock(house: House) -> None:
    """scene.toml's [clock] starts the kitchen at 08:00 on Wednesday 15 July 2026."""
    said = [e.text for e in house.say(["tell me the time"], "mother").events if e.source == "say"]
    assert len(said) == 1 and re.fullmatch(r"It is 08:0\d\.", said[0]), said
    said = [e.text for e in house.say(["tell me what day is tomorrow"], "mother").events if e.source == "say"]
    assert said == ["Tomorrow is Thursday, July 16."]
    said = [e.text for e in house.say(["tell me the name of your team"], "mother").events if e.source == "say"]
    assert said == ["My team's name is ViRbot VR."]


def test_the_movements_planner_takes_the_shortest_way_in_metres_not_in_hops() -> None:
    """A square room's far corner: straight along one long wall (one edge, 9 m) or by the two
    short legs through the middle (2 edges, 3 m): Dijkstra on length takes the middle; a
    blocked leg sends it the long way; an unknown place has no way."""
    from virbot_vr.mind.planner import MovementsPlanner

    g = nx.Graph()
    g.add_edge("door", "corner", length=9.0)
    g.add_edge("door", "middle", length=1.5)
    g.add_edge("middle", "corner", length=1.5)
    movements = MovementsPlanner(g)
    assert movements.best_global_path("door", "corner") == ("door", "middle", "corner")
    movements.blocked.add(frozenset(("middle", "corner")))
    assert movements.best_global_path("door", "corner") == ("door", "corner")
    assert movements.best_global_path("door", "attic") is None
